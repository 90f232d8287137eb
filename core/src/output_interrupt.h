// Paths that an interrupted run must not leave behind (staging folders and
// temporary files), shared by the output writers and the interrupt watcher.
#pragma once

#include <filesystem>
#include <mutex>

namespace hrad::detail {

/// Held while paths are registered, files are created in a staging folder or
/// moved into place. The interrupt watcher takes it and never gives it back,
/// so nothing is created or committed once it has started removing.
std::mutex& outputMutex();

/// Register or forget a path; the caller holds outputMutex().
void registerTemporary(const std::filesystem::path& p);
void forgetTemporary(const std::filesystem::path& p);

}  // namespace hrad::detail
