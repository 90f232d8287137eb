// A scratch folder per CLI test and `run`, which executes hrad inside it
// through the shell with its output captured (shared by the CLI test files).
#pragma once

#include "cli_process.h"

#include "../bad_input.h"

#include <gtest/gtest.h>

#include <algorithm>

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

    /// Entries of the scratch folder (hidden staging folders included).
    std::vector<std::string> entries() const {
        std::vector<std::string> names;
        for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename());
        return names;
    }

    /// Every file of corpus folder tests/data/FOLDER whose extension is one
    /// of `exts` (but `skip`): `hrad solve FILE` fails with exit code 1, one
    /// "hrad: error:" naming FOLDER/ and holding the file's expected message
    /// (bad_input.h), and writes nothing. Returns the number of files tried.
    std::size_t expectCorpusFails(const std::string& folder, const std::vector<std::string>& exts,
                                  const std::string& skip = "") {
        std::vector<fs::path> files;
        for (const auto& e : fs::directory_iterator(std::string(HRAD_TEST_DATA) + "/" + folder))
            if (std::find(exts.begin(), exts.end(), e.path().extension().string()) != exts.end() &&
                e.path().filename() != skip)
                files.push_back(e.path());
        std::sort(files.begin(), files.end());
        for (const fs::path& p : files) {
            const std::string want = expectedMessage(p);
            EXPECT_FALSE(want.empty()) << p << " has no '# expect:' line";
            if (want.empty()) continue;
            const Result r = run("solve " + quote(p.string()) + " --out out --render none");
            EXPECT_EQ(r.rc, 1) << p << "\n" << r.err;
            EXPECT_EQ(r.err.rfind("hrad: error: ", 0), 0u) << p << "\n" << r.err;
            EXPECT_NE(r.err.find(want), std::string::npos) << p << ": " << r.err;
            EXPECT_NE(r.err.find(folder + "/"), std::string::npos) << p << ": " << r.err;
            EXPECT_TRUE(r.out.empty()) << p;
            EXPECT_TRUE(entries().empty()) << p << ": output or staging folder left behind";
        }
        return files.size();
    }
};

}  // namespace hrad::testing
