// `hrad convert IN OUT`: a scene as OBJ+MTL or MGF, objects and materials
// kept (core/scene_writer.h).
#include "commands.h"

#include <hrad/core/error.h>
#include <hrad/core/log.h>
#include <hrad/core/scene_writer.h>

#include <fmt/os.h>

#include <cstdio>
#include <filesystem>

namespace hrad::cli {

namespace {

namespace fs = std::filesystem;

struct ConvertState {
    std::string in, out;
    SceneLoadOptions load;
    bool quiet = false;
};

std::string lower(std::string s) {
    for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

int runConvert(const ConvertState& st) {
    setQuiet(st.quiet);
    const fs::path out(st.out);
    const std::string ext = lower(out.extension().string());
    if (ext != ".obj" && ext != ".mgf")
        throw Error(fmt::format("{}: unknown output format: expected .obj or .mgf", st.out));
    SceneLoadOptions declared = st.load;  // two-sided materials as written
    declared.splitSides = false;
    const SceneSource src = loadSceneSource(st.in, declared);
    const Scene& scene = src.scene;
    const std::string comment = fmt::format("converted by hrad convert from {}", st.in);

    // Written under temporary names beside the output, then renamed: a
    // failure leaves no half-written file.
    const fs::path dir = out.parent_path().empty() ? fs::path(".") : out.parent_path();
    if (!fs::is_directory(dir)) throw Error(fmt::format("{}: no such folder", dir.string()));
    const fs::path tmp = dir / (".hrad-convert-" + out.filename().string());
    const fs::path tmpOut = tmp / out.filename();
    fs::remove_all(tmp);
    fs::create_directories(tmp);
    std::vector<std::string> files;
    try {
        if (ext == ".mgf") {
            writeMgf(scene, tmpOut, comment);
            files.push_back(out.filename().string());
        } else {
            const std::vector<std::string> twoSided = writeObj(scene, tmpOut, comment);
            files.push_back(out.filename().string());
            files.push_back(out.stem().string() + ".mtl");
            if (!twoSided.empty()) {
                // MTL cannot say two-sided: a scene file beside the OBJ does.
                const std::string toml = out.stem().string() + ".toml";
                auto f = fmt::output_file((tmp / toml).string());
                f.print("# {}\n# MTL has no two-sided flag; load this file to keep it.\n", comment);
                f.print("[[mesh]]\nfile = \"{}\"\n", out.filename().string());
                for (const std::string& m : twoSided)
                    f.print("[materials.\"{}\"]\ntwo_sided = true\n", m);
                files.push_back(toml);
                log().warn(
                    "{} of {} materials are two-sided, which MTL cannot say: {} declares "
                    "them (load that file instead of the OBJ)",
                    twoSided.size(), scene.materials.size(), (dir / toml).string());
            }
        }
        for (const std::string& f : files) fs::rename(tmp / f, dir / f);
    } catch (...) {
        fs::remove_all(tmp);
        throw;
    }
    fs::remove_all(tmp);
    std::printf("wrote %s: %zu patches, %zu materials, %zu objects\n", st.out.c_str(),
                scene.patches.size(), scene.materials.size(), scene.groups.size());
    return 0;
}

}  // namespace

Command addConvertCommand(CLI::App& app) {
    auto st = std::make_shared<ConvertState>();
    CLI::App* sub = app.add_subcommand(
        "convert",
        "Convert a scene to OBJ+MTL (OUT.obj, OUT.mtl, and OUT.toml for two-sided materials) "
        "or to MGF (OUT.mgf), keeping objects and materials");
    sub->add_option("in", st->in, "Built-in scene name, .obj or .mgf file, or .toml scene file")
        ->required();
    sub->add_option("out", st->out, "Output file: .obj or .mgf")->required();
    addSceneLoadOptions(*sub, st->load);
    sub->add_flag("-q,--quiet", st->quiet, "No warnings on stderr, errors only");
    return {sub, [st] { return runConvert(*st); }};
}

}  // namespace hrad::cli
