// `hrad info`: what a scene holds, without solving it.
#include "commands.h"

#include <hrad/core/error.h>
#include <hrad/core/log.h>
#include <hrad/evaluation/reference_cache.h>

#include <cstdio>

namespace hrad::cli {
using namespace hrad::evaluation;

namespace {

struct InfoState {
    std::string scene;
    SceneLoadOptions load;
    bool json = false;
};

int runInfo(const InfoState& st) {
    SceneLoadOptions declared = st.load;  // two-sided materials as written
    declared.splitSides = false;
    const SceneSource src = loadSceneSource(st.scene, declared);
    const Scene& s = src.scene;

    std::vector<int> patchesPerMaterial(s.materials.size(), 0);
    std::vector<double> areaPerMaterial(s.materials.size(), 0.0);
    int emitters = 0;
    double area = 0.0;
    for (const Patch& p : s.patches) {
        ++patchesPerMaterial[p.material];
        areaPerMaterial[p.material] += p.area;
        area += p.area;
        emitters += s.material(p).isEmitter();
    }
    const Bounds3 b = s.bounds();
    const Color power = s.emittedPower();

    if (st.json) {
        nlohmann::json j;
        j["scene"] = st.scene;
        j["files"] = s.files;
        j["patches"] = s.patches.size();
        j["emitters"] = emitters;
        j["area"] = area;
        j["diameter"] = s.diameter();
        j["bounds"] = {{"min", {b.lo.x, b.lo.y, b.lo.z}}, {"max", {b.hi.x, b.hi.y, b.hi.z}}};
        j["emitted_power"] = {power.x, power.y, power.z};
        // The content key of the reference caches (hrad's and the sweeps').
        j["digest"] = sceneDigest(s);
        j["materials"] = nlohmann::json::array();
        for (std::size_t m = 0; m < s.materials.size(); ++m) {
            const Material& mat = s.materials[m];
            j["materials"].push_back(
                {{"name", mat.name},
                 {"reflectance", {mat.reflectance.x, mat.reflectance.y, mat.reflectance.z}},
                 {"emission", {mat.emission.x, mat.emission.y, mat.emission.z}},
                 {"two_sided", mat.twoSided},
                 {"patches", patchesPerMaterial[m]},
                 {"area", areaPerMaterial[m]}});
        }
        j["groups"] = s.groups;
        if (s.camera)
            j["camera"] = {
                {"position", {s.camera->position.x, s.camera->position.y, s.camera->position.z}},
                {"target", {s.camera->target.x, s.camera->target.y, s.camera->target.z}},
                {"fov", s.camera->verticalFovDeg},
                {"resolution", {s.camera->width, s.camera->height}}};
        j["options"] = src.options;
        j["warnings"] = s.warnings;
        std::printf("%s\n", j.dump(2).c_str());
        return 0;
    }

    std::printf("scene      %s\n", st.scene.c_str());
    for (const std::string& f : s.files) std::printf("file       %s\n", f.c_str());
    std::printf("patches    %zu (total area %.6g)\n", s.patches.size(), area);
    std::printf("emitters   %d patches, emitted power (%.6g, %.6g, %.6g)\n", emitters, power.x,
                power.y, power.z);
    std::printf("bounds     (%.6g, %.6g, %.6g) - (%.6g, %.6g, %.6g), diameter %.6g\n", b.lo.x,
                b.lo.y, b.lo.z, b.hi.x, b.hi.y, b.hi.z, s.diameter());
    std::printf("objects    %zu (OBJ o/g, MGF o paths)\n", s.groups.size());
    constexpr std::size_t kShown = 12;
    for (std::size_t g = 0; g < std::min(s.groups.size(), kShown); ++g)
        std::printf("  %s\n", s.groups[g].c_str());
    if (s.groups.size() > kShown) std::printf("  ... (--json lists all)\n");
    std::printf("materials  %zu\n", s.materials.size());
    for (std::size_t m = 0; m < s.materials.size(); ++m) {
        const Material& mat = s.materials[m];
        std::printf("  %-16s rho (%.3g, %.3g, %.3g)  Le (%.6g, %.6g, %.6g)%s  %d patches\n",
                    mat.name.c_str(), mat.reflectance.x, mat.reflectance.y, mat.reflectance.z,
                    mat.emission.x, mat.emission.y, mat.emission.z,
                    mat.twoSided ? "  two-sided" : "", patchesPerMaterial[m]);
    }
    if (s.camera)
        std::printf("camera     at (%.6g, %.6g, %.6g) to (%.6g, %.6g, %.6g), fov %.4g, %d x %d\n",
                    s.camera->position.x, s.camera->position.y, s.camera->position.z,
                    s.camera->target.x, s.camera->target.y, s.camera->target.z,
                    s.camera->verticalFovDeg, s.camera->width, s.camera->height);
    else
        std::printf("camera     none (solve uses a default view)\n");
    for (const auto& [k, v] : src.options)
        std::printf("option     %s = %s\n", k.c_str(), v.c_str());
    std::printf("warnings   %zu\n", s.warnings.size());
    for (const std::string& w : s.warnings) std::printf("  %s\n", w.c_str());
    return 0;
}

}  // namespace

Command addInfoCommand(CLI::App& app) {
    auto st = std::make_shared<InfoState>();
    CLI::App* sub = app.add_subcommand(
        "info", "Describe a scene: patches, materials, emitters, bounds, camera, warnings");
    sub->add_option(
           "scene", st->scene,
           "Built-in scene name, .obj, .mgf or Assimp (.ply, ...) file, or .toml scene file")
        ->required();
    addSceneLoadOptions(*sub, st->load);
    sub->add_flag("--json", st->json, "Print JSON instead of text");
    sub->add_flag(
        "-q,--quiet", [](std::int64_t) { setQuiet(true); }, "No warnings on stderr, errors only");
    return {sub, [st] { return runInfo(*st); }};
}

}  // namespace hrad::cli
