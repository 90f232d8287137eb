// libFuzzer target for a scene file's [options] table as `hrad solve` applies
// it: the TOML is read, every key must name a solve option and every value
// pass that option's checks, or the run stops with hrad::Error; nothing else
// (crash, CLI11 exception, hang) is allowed. Use with tests/fuzz/toml.dict.
#include "commands.h"
#include "fuzz_support.h"

#include <hrad/core/error.h>
#include <hrad/core/log.h>
#include <hrad/core/scene_file.h>

#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    static const bool quiet = (hrad::setQuiet(true), true);
    (void)quiet;
    static const auto path = hrad::fuzz::scratchDir("options") / "scene.toml";
    // A mesh that resolves, then the fuzzer's options.
    hrad::fuzz::writeInput(path, data, size, "[[mesh]]\nfile = \"m.obj\"\n[options]\n");
    try {
        const hrad::SceneSource src = hrad::loadSceneFile(path);
        CLI::App app("fuzz", "solve");
        hrad::cli::MethodOptions method;
        hrad::cli::RunOptions run;
        hrad::cli::addMethodOptions(app, method);
        hrad::cli::addRunOptions(app, run);
        const auto applied = hrad::cli::applySceneOptions(app, src, path.string());
        (void)hrad::cli::parametersJson(app, applied, hrad::cli::optionValues(method, run));
    } catch (const hrad::Error&) {
    }
    return 0;
}
