// libFuzzer target for the surface-point CSV reader of `hrad reference
// --points` and `solve --reference`: any input either gives points on the
// built-in Cornell box with values, or throws hrad::Error; nothing else.
#include "commands.h"
#include "method_reference.h"
#include "reference_error.h"

#include <hrad/core/builtin_scenes.h>
#include <hrad/core/error.h>
#include <hrad/core/log.h>

#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>

// main.cpp, which defines these, is not part of the fuzz target.
namespace hrad::cli {
const std::vector<std::string>& commandLine() {
    static const std::vector<std::string> args{"hrad"};
    return args;
}
void setCommandLine(int, char**) {}
}  // namespace hrad::cli

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    static const bool quiet = (hrad::setQuiet(true), true);
    (void)quiet;
    static const hrad::Scene scene = hrad::builtinScene("cornell");
    static const std::string path = (std::filesystem::temp_directory_path() /
                                     ("hrad-fuzz-" + std::to_string(getpid()) + ".csv"))
                                        .string();
    {
        std::ofstream out(path, std::ios::binary | std::ios::trunc);
        out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
    }
    try {
        const hrad::cli::ReferenceInput in = hrad::cli::referenceFromCsv(scene, path);
        if (in.values.size() != in.points.size()) __builtin_trap();
    } catch (const hrad::Error&) {
    }
    return 0;
}
