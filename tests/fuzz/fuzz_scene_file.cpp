// libFuzzer target for the TOML scene-file reader. The input is written to a
// scene file beside the meshes that the seed scenes name (ok_scene.obj of the
// bad-input corpus, the Cornell box) and a small m.obj, so that [[mesh]]
// entries resolve and the mesh loading behind them is reached. Use with the
// dictionary tests/fuzz/toml.dict.
#include "fuzz_support.h"

#include <hrad/core/error.h>
#include <hrad/core/log.h>
#include <hrad/core/scene_file.h>

#include <cstdint>
#include <filesystem>

namespace {

std::filesystem::path workDir() {
    static const std::filesystem::path dir = [] {
        auto d = hrad::fuzz::scratchDir("scene");
        const std::filesystem::path bad = std::filesystem::path(HRAD_TEST_DATA) / "bad";
        const std::filesystem::path scenes(HRAD_SCENES);
        for (const auto& f : {bad / "ok_scene.obj", bad / "ok.mtl", scenes / "cornell_box.obj",
                              scenes / "cornell_box.mtl"}) {
            std::error_code ec;
            std::filesystem::copy_file(f, d / f.filename(),
                                       std::filesystem::copy_options::overwrite_existing, ec);
        }
        return d;
    }();
    return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    static const bool quiet = (hrad::setQuiet(true), true);
    (void)quiet;
    static const auto path = workDir() / "scene.toml";
    hrad::fuzz::writeInput(path, data, size);
    try {
        hrad::loadSceneFile(path);
    } catch (const hrad::Error&) {
    }
    return 0;
}
