// A scratch folder per CLI test and `run`, which executes hrad inside it
// through the shell with its output captured (shared by the CLI test files).
#pragma once

#include "cli_process.h"

#include <cstdlib>
#include <string>
#include <vector>

namespace hrad::testing {

inline std::string readText(const fs::path& p) {
    return readBytes(p);
}

/// The comma-separated cells of every line of a CSV file (header included).
inline std::vector<std::vector<std::string>> readCsvRows(const fs::path& p) {
    std::ifstream in(p);
    std::vector<std::vector<std::string>> rows;
    std::string line;
    while (std::getline(in, line)) {
        std::vector<std::string> cells;
        std::stringstream ss(line);
        std::string c;
        while (std::getline(ss, c, ',')) cells.push_back(c);
        rows.push_back(cells);
    }
    return rows;
}

/// `s` in single quotes for the shell.
inline std::string quote(const std::string& s) {
    std::string q = "'";
    for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return q + "'";
}

class CliFixture : public ::testing::Test {
  protected:
    fs::path dir;

    void SetUp() override {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        dir = fs::temp_directory_path() / (std::string("hrad-test-") + info->test_suite_name() +
                                           "-" + info->name() + "-" + std::to_string(getpid()));
        fs::remove_all(dir);
        fs::create_directories(dir);
    }
    void TearDown() override { fs::remove_all(dir); }

    struct Result {
        int rc = -1;
        std::string out, err;
    };
    /// Run `hrad ARGS` in the scratch folder (ARGS as the shell splits them).
    Result run(const std::string& args) {
        const fs::path o = dir / ".stdout", e = dir / ".stderr";
        const std::string cmd = "cd " + quote(dir.string()) + " && " + quote(HRAD_CLI) + " " +
                                args + " >" + quote(o.string()) + " 2>" + quote(e.string());
        const int status = std::system(cmd.c_str());
        Result r;
        r.rc = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
        r.out = readText(o);
        r.err = readText(e);
        fs::remove(o);
        fs::remove(e);
        return r;
    }
};

}  // namespace hrad::testing
