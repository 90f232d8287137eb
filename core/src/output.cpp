// Atomic output folders and atomic text files.
#include <hrad/core/error.h>
#include <hrad/core/output_dir.h>

#include "output_interrupt.h"

#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <mutex>
#include <system_error>

namespace hrad {

namespace fs = std::filesystem;

namespace {

std::string tmpName(const fs::path& p) {
    return fmt::format(".{}.tmp-{}", p.filename().string(), static_cast<long>(::getpid()));
}

// The nearest folder at or above `p` that exists, so that a staging folder
// can be placed without creating anything that would outlive a failed run.
fs::path existingAncestor(fs::path p) {
    if (p.empty()) return fs::current_path();
    std::error_code ec;
    while (!p.empty() && !fs::is_directory(p, ec)) {
        if (!p.has_parent_path() || p.parent_path() == p) return fs::current_path();
        p = p.parent_path();
    }
    return p.empty() ? fs::current_path() : p;
}

}  // namespace

OutputDir::OutputDir(fs::path target) : target_(std::move(target)) {
    if (target_.empty()) throw Error("output folder: empty path");
    // Normalise "out/" to "out" so that filename() names the folder.
    if (!target_.has_filename()) target_ = target_.parent_path();
    std::error_code ec;
    if (fs::exists(target_, ec) && !fs::is_directory(target_, ec))
        throw Error(fmt::format("{}: output path exists and is not a folder", target_.string()));
    // Beside the target if its parent exists, else in the nearest existing
    // ancestor (same file system, so commit() can rename).
    staging_ = existingAncestor(target_.parent_path()) / tmpName(target_);
    std::lock_guard lock(detail::outputMutex());
    fs::remove_all(staging_, ec);
    fs::create_directories(staging_, ec);
    if (ec)
        throw Error(
            fmt::format("{}: cannot create staging folder: {}", staging_.string(), ec.message()));
    detail::registerTemporary(staging_);
}

OutputDir::~OutputDir() {
    if (staging_.empty()) return;
    std::lock_guard lock(detail::outputMutex());
    std::error_code ec;
    fs::remove_all(staging_, ec);
    detail::forgetTemporary(staging_);
}

fs::path OutputDir::file(const std::string& name) {
    HRAD_ASSERT(!committed_, "OutputDir::file after commit");
    const fs::path rel = fs::path(name).lexically_normal();
    if (rel.empty() || rel.is_absolute() || *rel.begin() == "..")
        throw Error(fmt::format("output file name '{}' must be relative to the folder", name));
    const fs::path p = staging_ / rel;
    std::lock_guard lock(detail::outputMutex());
    std::error_code ec;
    fs::create_directories(p.parent_path(), ec);
    if (ec)
        throw Error(
            fmt::format("{}: cannot create folder: {}", p.parent_path().string(), ec.message()));
    if (std::find(names_.begin(), names_.end(), rel.string()) == names_.end())
        names_.push_back(rel.string());
    return p;
}

void OutputDir::commit() {
    HRAD_ASSERT(!committed_, "OutputDir::commit twice");
    // An interrupt waits for the whole set to be in place.
    std::lock_guard lock(detail::outputMutex());
    std::error_code ec;
    fs::create_directories(target_, ec);
    if (ec)
        throw Error(
            fmt::format("{}: cannot create output folder: {}", target_.string(), ec.message()));
    // rename(2) replaces an existing file of the same name atomically, so a
    // reader sees either the old or the new version of each file.
    for (const std::string& name : names_) {
        const fs::path from = staging_ / name, to = target_ / name;
        if (!fs::exists(from, ec)) continue;  // announced but not written
        fs::create_directories(to.parent_path(), ec);
        fs::rename(from, to, ec);
        if (ec)
            throw Error(fmt::format("{}: cannot move into place: {}", to.string(), ec.message()));
    }
    committed_ = true;
    fs::remove_all(staging_, ec);
    detail::forgetTemporary(staging_);
    staging_.clear();
}

void writeTextFile(const fs::path& path, const std::string& text) {
    const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
    const fs::path tmp = dir / tmpName(path);
    {
        // Created and registered together, so an interrupt removes it.
        std::unique_lock lock(detail::outputMutex());
        std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
        if (!f) throw Error(fmt::format("{}: cannot open for writing", tmp.string()));
        detail::registerTemporary(tmp);
        lock.unlock();
        f.write(text.data(), std::streamsize(text.size()));
        f.flush();
        if (!f) {
            std::lock_guard relock(detail::outputMutex());
            std::error_code ec;
            fs::remove(tmp, ec);
            detail::forgetTemporary(tmp);
            throw Error(fmt::format("{}: write failed", tmp.string()));
        }
    }
    std::lock_guard lock(detail::outputMutex());
    detail::forgetTemporary(tmp);
    std::error_code ec;
    fs::rename(tmp, path, ec);
    if (ec) {
        fs::remove(tmp, ec);
        throw Error(fmt::format("{}: cannot rename into place", path.string()));
    }
}

}  // namespace hrad
