// libFuzzer target for the TOML scene-file reader. The input is written to a
// scene file beside the meshes that the seed scenes name (ok_scene.obj of the
// bad-input corpus, the Cornell box) and a small m.obj, so that [[mesh]]
// entries resolve and the mesh loading behind them is reached. Use with the
// dictionary tests/fuzz/toml.dict.
#include <hrad/core/error.h>
#include <hrad/core/log.h>
#include <hrad/core/scene_file.h>

#include <unistd.h>
#include <cstdint>
#include <filesystem>
#include <fstream>

namespace {

std::filesystem::path workDir() {
    static const std::filesystem::path dir = [] {
        auto d = std::filesystem::temp_directory_path() / ("hrad-fuzz-" + std::to_string(getpid()));
        std::filesystem::create_directories(d);
        std::ofstream(d / "m.mtl") << "newmtl light\nKd 0.5 0.5 0.5\nKe 1 1 1\n";
        std::ofstream(d / "m.obj")
            << "mtllib m.mtl\nusemtl light\nv 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 3\n";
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
    const auto path = workDir() / "scene.toml";
    {
        std::ofstream out(path, std::ios::binary);
        out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
    }
    try {
        hrad::loadSceneFile(path);
    } catch (const hrad::Error&) {
    }
    return 0;
}
