// Atomic output folders and atomic text files.
#include <hrad/core/error.h>
#include <hrad/core/output_dir.h>

#include "output_interrupt.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cerrno>
#include <set>
#include <sstream>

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

// Removes the staging folders and temporary files that runs killed by
// SIGKILL (or a crash) left beside `target`: `.NAME.tmp-PID` whose process
// is gone.
void removeStaleTemporaries(const fs::path& dir, const fs::path& target) {
    const std::string prefix = fmt::format(".{}.tmp-", target.filename().string());
    std::error_code ec;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
        const std::string name = it->path().filename().string();
        if (name.rfind(prefix, 0) != 0) continue;
        const std::string rest = name.substr(prefix.size());
        std::size_t used = 0;
        long pid = 0;
        try {
            pid = std::stol(rest, &used);
        } catch (const std::exception&) {
            continue;
        }
        const std::string suffix = rest.substr(used);
        if (pid <= 0 || pid == long(::getpid()) || (!suffix.empty() && suffix != ".removing"))
            continue;
        if (::kill(pid_t(pid), 0) == 0 || errno != ESRCH) continue;  // alive, or not ours
        std::error_code rec;
        fs::remove_all(it->path(), rec);
    }
}

// The names of the files the last commit moved into a folder, one a line, so
// that the next commit removes those it does not write again.
constexpr const char* kManifest = ".hrad-outputs";

std::vector<std::string> readManifest(const fs::path& dir) {
    std::vector<std::string> names;
    std::ifstream in(dir / kManifest);
    for (std::string line; std::getline(in, line);) {
        const fs::path rel = fs::path(line).lexically_normal();
        if (!line.empty() && !rel.is_absolute() && *rel.begin() != ".." && line != kManifest)
            names.push_back(rel.string());
    }
    return names;
}

/// An exclusive flock(2) on a folder while it lives: commits of concurrent
/// processes into one folder follow each other.
class FolderLock {
  public:
    explicit FolderLock(const fs::path& dir) : fd_(::open(dir.c_str(), O_RDONLY | O_DIRECTORY)) {
        if (fd_ >= 0)
            while (::flock(fd_, LOCK_EX) != 0 && errno == EINTR) {
            }
    }
    ~FolderLock() {
        if (fd_ >= 0) ::close(fd_);  // releases the lock
    }
    FolderLock(const FolderLock&) = delete;
    FolderLock& operator=(const FolderLock&) = delete;

  private:
    int fd_;
};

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
    const fs::path parent = existingAncestor(target_.parent_path());
    staging_ = parent / tmpName(target_);
    std::lock_guard lock(detail::outputMutex());
    removeStaleTemporaries(parent, target_);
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
    // The folder's hrad outputs are replaced as a whole: files of the
    // previous commit that this one does not write again are removed, so no
    // stale dm_mesh.vtp sits beside a new stats.json. Other files stay.
    const FolderLock folderLock(target_);
    const std::vector<std::string> previous = readManifest(target_);
    // rename(2) replaces an existing file of the same name atomically, so a
    // reader sees either the old or the new version of each file.
    std::set<std::string> written;
    for (const std::string& name : names_) {
        const fs::path from = staging_ / name, to = target_ / name;
        if (!fs::exists(from, ec)) continue;  // announced but not written
        fs::create_directories(to.parent_path(), ec);
        fs::rename(from, to, ec);
        if (ec)
            throw Error(fmt::format("{}: cannot move into place: {}", to.string(), ec.message()));
        written.insert(name);
    }
    std::ostringstream manifest;
    for (const std::string& name : written) manifest << name << '\n';
    {
        const fs::path tmp = staging_ / kManifest;
        std::ofstream(tmp, std::ios::binary) << manifest.str();
        fs::rename(tmp, target_ / kManifest, ec);
        if (ec)
            throw Error(fmt::format("{}: cannot write the list of outputs: {}",
                                    (target_ / kManifest).string(), ec.message()));
    }
    for (const std::string& name : previous) {
        if (written.count(name)) continue;
        const fs::path stale = target_ / name;
        if (fs::is_regular_file(fs::symlink_status(stale, ec))) fs::remove(stale, ec);
        // Folders the stale file leaves empty go too (remove() keeps others).
        for (fs::path d = stale.parent_path(); d != target_ && d.has_relative_path();
             d = d.parent_path())
            if (!fs::remove(d, ec)) break;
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
