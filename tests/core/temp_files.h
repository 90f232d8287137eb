// Shared by the reader tests: a fresh folder per test to write input files
// into, and searches of a scene's warnings.
#pragma once

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <unistd.h>

namespace hrad::test_files {

/// A fixture with its own folder, removed after the test.
class TempFiles : public ::testing::Test {
  protected:
    void SetUp() override {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        dir_ = std::filesystem::temp_directory_path() /
               fmt::format("hrad_{}_{}_{}", info->test_suite_name(), info->name(), ::getpid());
        std::filesystem::remove_all(dir_);
        std::filesystem::create_directories(dir_);
    }
    void TearDown() override { std::filesystem::remove_all(dir_); }

    /// Write `text` (bytes as given) to `name` in the folder.
    std::filesystem::path write(const std::string& name, const std::string& text) {
        const std::filesystem::path p = dir_ / name;
        std::filesystem::create_directories(p.parent_path());
        std::ofstream(p, std::ios::binary) << text;
        return p;
    }

    std::filesystem::path dir_;
};

inline int countContaining(const std::vector<std::string>& v, const std::string& what) {
    int n = 0;
    for (const std::string& s : v) n += s.find(what) != std::string::npos;
    return n;
}

inline bool contains(const std::vector<std::string>& v, const std::string& what) {
    return countContaining(v, what) > 0;
}

}  // namespace hrad::test_files
