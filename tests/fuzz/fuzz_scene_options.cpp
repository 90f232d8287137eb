// libFuzzer target for a scene file's [options] table as `hrad solve` applies
// it: the TOML is read, every key must name a solve option and every value
// pass that option's checks, or the run stops with hrad::Error; nothing else
// (crash, CLI11 exception, hang) is allowed. Use with tests/fuzz/toml.dict.
#include "commands.h"

#include <hrad/core/error.h>
#include <hrad/core/log.h>
#include <hrad/core/scene_file.h>

#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>

namespace hrad::cli {
const std::vector<std::string>& commandLine() {
    static const std::vector<std::string> args{"hrad"};
    return args;
}
void setCommandLine(int, char**) {}
}  // namespace hrad::cli

namespace {

std::filesystem::path workDir() {
    static const std::filesystem::path dir = [] {
        auto d = std::filesystem::temp_directory_path() /
                 ("hrad-fuzz-options-" + std::to_string(getpid()));
        std::filesystem::create_directories(d);
        std::ofstream(d / "m.mtl") << "newmtl light\nKd 0.5 0.5 0.5\nKe 1 1 1\n";
        std::ofstream(d / "m.obj")
            << "mtllib m.mtl\nusemtl light\nv 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 3\n";
        return d;
    }();
    return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    static const bool quiet = (hrad::setQuiet(true), true);
    (void)quiet;
    const auto path = workDir() / "scene.toml";
    {
        // A mesh that resolves, then the fuzzer's options.
        std::ofstream out(path, std::ios::binary | std::ios::trunc);
        out << "[[mesh]]\nfile = \"m.obj\"\n[options]\n";
        out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
    }
    try {
        const hrad::SceneSource src = hrad::loadSceneFile(path);
        CLI::App app("fuzz", "solve");
        hrad::cli::MethodOptions method;
        hrad::cli::RunOptions run;
        hrad::cli::addMethodOptions(app, method);
        hrad::cli::addRunOptions(app, run);
        const auto applied = hrad::cli::applySceneOptions(app, src, path.string());
        (void)hrad::cli::parametersJson(app, applied);
    } catch (const hrad::Error&) {
    }
    return 0;
}
