// What a file of the malformed-input corpus (tests/data/bad) must report:
// shared by the loader tests and the CLI tests.
#pragma once

#include <filesystem>
#include <fstream>
#include <string>

namespace hrad::testing {

/// The expected message fragment: the file's "# expect: ..." first line, or
/// a fixed table for files that cannot carry a comment.
inline std::string expectedMessage(const std::filesystem::path& p) {
    const std::string n = p.filename().string();
    if (n == "obj_empty_file.obj") return "no polygons";
    if (n == "obj_truncated.obj") return "at least 3";
    if (n == "obj_binary.obj") return "binary data";
    std::ifstream in(p);
    std::string line;
    std::getline(in, line);
    const std::string tag = "# expect: ";
    return line.rfind(tag, 0) == 0 ? line.substr(tag.size()) : "";
}

}  // namespace hrad::testing
