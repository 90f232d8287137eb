// Atomic output: a run's folder staged and moved into place by commit(), and
// single files written under a temporary name and renamed.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace hrad {

/// Files of a run are written into a hidden staging folder beside the target
/// and moved into it by commit(): a run that fails or is interrupted leaves
/// the previous complete files, or none, never a half-written set.
class OutputDir {
  public:
    explicit OutputDir(std::filesystem::path target);
    ~OutputDir();  ///< removes the staging folder if commit() was not reached
    OutputDir(const OutputDir&) = delete;
    OutputDir& operator=(const OutputDir&) = delete;

    /// Path inside the staging folder for a file that will end up as target/name.
    std::filesystem::path file(const std::string& name);
    void commit();
    const std::filesystem::path& target() const { return target_; }

  private:
    std::filesystem::path target_, staging_;
    std::vector<std::string> names_;
    bool committed_ = false;
};

/// Write a file atomically (temporary name in the same folder, then rename).
void writeTextFile(const std::filesystem::path& path, const std::string& text);

}  // namespace hrad
