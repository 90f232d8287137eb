// What the fuzz targets share: a scratch folder per process with a small
// valid mesh (m.obj, m.mtl) that scene files can name, and the input written
// to a file there for the readers that take a path.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

namespace hrad::fuzz {

/// temp/hrad-fuzz-TAG-PID, made once, holding m.obj (one emitting triangle)
/// and its m.mtl.
inline std::filesystem::path scratchDir(const std::string& tag) {
    auto d = std::filesystem::temp_directory_path() /
             ("hrad-fuzz-" + tag + "-" + std::to_string(getpid()));
    std::filesystem::create_directories(d);
    std::ofstream(d / "m.mtl") << "newmtl light\nKd 0.5 0.5 0.5\nKe 1 1 1\n";
    std::ofstream(d / "m.obj")
        << "mtllib m.mtl\nusemtl light\nv 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 3\n";
    return d;
}

/// Writes `prefix` then the fuzzer's bytes to `path`, replacing it.
inline void writeInput(const std::filesystem::path& path, const std::uint8_t* data,
                       std::size_t size, const std::string& prefix = "") {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << prefix;
    out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
}

}  // namespace hrad::fuzz
