// `hrad compare`: solve a scene with a reference and a method, resample both
// on common points (the element centroids of both meshes) and report their
// relative differences; render both and picture their relative difference.
#include "commands.h"
#include "method_reference.h"
#include "solution_image.h"

#include <hrad/core/difference_image.h>
#include <hrad/core/error.h>
#include <hrad/core/image.h>
#include <hrad/core/log.h>
#include <hrad/core/output_dir.h>
#include <hrad/core/peak_memory.h>
#include <hrad/core/phase_timer.h>
#include <hrad/core/visibility.h>
#include <hrad/core/vtk_io.h>
#include <hrad/evaluation/error_metrics.h>
#include <hrad/evaluation/image_error.h>

#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>

#ifndef HRAD_VERSION
#define HRAD_VERSION "unknown"
#endif

namespace hrad::cli {
using namespace hrad::evaluation;

namespace {

/// Stratified samples per pixel of the two images (deterministic per pixel,
/// so the two differ by the solutions alone, not by sampling).
constexpr int kImageSpp = 4;

struct CompareState {
    std::string scene;
    SceneLoadOptions load;
    std::string reference = "uniform:256";
    std::string sample = "flat";
    std::string out;
    std::string resolution;  ///< of the images; empty: the camera's
    MethodOptions method;
    RunOptions run;
    CacheOptions cache;
};

int runCompare(CLI::App& app, CompareState& st) {
    std::optional<tbb::global_control> threads;
    PhaseTimer timer;
    timer.start("load");
    setQuiet(st.run.quiet);
    const SceneSource src = loadSceneSource(st.scene, st.load);
    const std::vector<std::string> fromScene = applySceneOptions(app, src, st.scene);
    setQuiet(st.run.quiet);
    st.run.threads = capThreads(st.run.threads, threadsSource(fromScene));
    if (st.run.threads > 0)
        threads.emplace(tbb::global_control::max_allowed_parallelism, std::size_t(st.run.threads));
    const Scene& scene = src.scene;
    MethodReference refSpec = parseMethodReference(st.reference, "--reference");

    std::string target = st.out;
    if (target.empty()) {
        std::string stem = std::filesystem::path(st.scene).stem().string();
        target = (std::filesystem::path("out") / (stem + "-compare")).string();
    }
    OutputDir out(target);

    timer.start("visibility");
    const Visibility vis(scene);

    timer.start("reference");
    log().info("reference: {}", st.reference);
    MethodOptions solRun = st.method;
    refSpec.options.threads = solRun.threads = st.run.threads;
    const ReferenceSolution cached = solveReference(refSpec, scene, vis, st.cache);
    MeshSolution ref = cached.solution;
    const std::uint64_t refRays = vis.raysCast();
    timer.start("method");
    log().info("method: {}", st.method.method);
    MeshSolution sol = std::move(runMethod(solRun, scene, vis, {}, logProgress()).evaluated());
    const std::uint64_t solRays = vis.raysCast() - refRays;
    for (MeshSolution* s : {&ref, &sol})
        if (s->vertexRadiosity.size() != s->vertices.size()) s->reconstructVertexRadiosity();

    timer.start("compare");
    const SolutionField fRef(scene, ref), fSol(scene, sol);
    const bool smooth = st.sample == "smooth";
    auto at = [&](const SolutionField& f, int patch, Vec3 p) {
        return smooth ? f.smooth(patch, p) : f.flat(patch, p);
    };
    // Both point sets, each point weighted by half its element's area.
    std::vector<Color> values, reference;
    std::vector<double> weights;
    auto accumulate = [&](Color a, Color r, double w) {
        values.push_back(a);
        reference.push_back(r);
        weights.push_back(w);
    };
    auto differences = [&](const MeshSolution& m, const SolutionField& self,
                           const SolutionField& other, bool isRef) {
        std::vector<Color> diff(m.size());
        for (std::size_t e = 0; e < m.size(); ++e) {
            const Vec3 c = polygonCentroid(m.polygon(e));
            const int p = m.patch[e];
            const Color mine = smooth ? self.smooth(p, c) : m.radiosity[e];
            const Color theirs = at(other, p, c);
            diff[e] = mine - theirs;
            if (isRef)
                accumulate(theirs, mine, 0.5 * m.area[e]);
            else
                accumulate(mine, theirs, 0.5 * m.area[e]);
        }
        return diff;
    };
    ref.extraCellData.push_back(
        DataArray::colors("difference", differences(ref, fRef, fSol, true)));
    sol.extraCellData.push_back(
        DataArray::colors("difference", differences(sol, fSol, fRef, false)));
    const RelativeErrors m = relativeErrors(values, reference, weights).rgb;

    // Both solutions seen by the scene's camera, sampled as --sample says, and
    // their relative difference as a false-colour picture (as image-error's).
    timer.start("render");
    const Camera cam = solutionCamera(scene, st.resolution);
    const Image refImage = renderImage(vis, cam, solutionShade(fRef, smooth), kImageSpp);
    const Image solImage = renderImage(vis, cam, solutionShade(fSol, smooth), kImageSpp);
    const double diffRange =
        writeRelativeDifferencePng(out.file("compare_diff.png"), solImage, refImage);

    timer.start("output");
    writeExr(out.file("reference.exr"), refImage);
    writeExr(out.file("method.exr"), solImage);
    writeVtp(out.file("reference.vtp"), toPolyData(scene, ref));
    writeVtp(out.file("method.vtp"), toPolyData(scene, sol));
    writeVtm(out.file("compare.vtm"), {{"reference", "reference.vtp"}, {"method", "method.vtp"}});
    timer.stop();
    nlohmann::json j = {
        {"version", HRAD_VERSION},
        {"command", commandLine()},
        {"scene", st.scene},
        {"reference",
         {{"spec", st.reference},
          {"elements", ref.size()},
          {"rays", refRays},
          {"cache", cached.toJson()},
          {"stats", ref.stats}}},
        {"method",
         {{"name", st.method.method},
          {"elements", sol.size()},
          {"rays", solRays},
          {"stats", sol.stats}}},
        {"sample", st.sample},
        {"points", ref.size() + sol.size()},
        {"differences", {{"relative_l1", m.l1}, {"relative_l2", m.l2}, {"relative_max", m.max}}},
        {"images",
         {{"width", cam.width},
          {"height", cam.height},
          {"spp", kImageSpp},
          {"method", "method.exr"},
          {"reference", "reference.exr"},
          {"difference_image", {{"file", "compare_diff.png"}, {"range", diffRange}}},
          {"image_error", imageError(solImage, refImage).toJson()}}},
        {"phases", timer.toJson()},
        {"peak_memory_bytes", peakMemoryBytes()},
        {"options", parametersJson(app, fromScene, optionValues(st.method, st.run))},
    };
    writeTextFile(out.file("compare.json"), j.dump(2) + "\n");
    out.commit();

    std::printf("hrad compare: %s (%zu elements) against %s (%zu elements)\n",
                st.method.method.c_str(), sol.size(), st.reference.c_str(), ref.size());
    if (cached.fromCache)
        std::printf("  reference loaded from the cache %s\n", cached.file.c_str());
    std::printf("  relative L1 %.6g, L2 %.6g, max %.6g\n", m.l1, m.l2, m.max);
    std::printf("  relative difference image (colour bar +-%g%%): %s\n", 100.0 * diffRange,
                (std::filesystem::path(target) / "compare_diff.png").string().c_str());
    std::printf("  output: %s\n", target.c_str());
    return 0;
}

}  // namespace

Command addCompareCommand(CLI::App& app) {
    auto st = std::make_shared<CompareState>();
    CLI::App* sub = app.add_subcommand(
        "compare",
        "Solve a scene with a reference and a method; write both meshes with a `difference` "
        "field (compare.vtm), both camera images (reference.exr, method.exr) with their "
        "relative difference as a false-colour compare_diff.png, and relative L1/L2/max "
        "differences (compare.json, stdout)");
    sub->add_option("scene", st->scene,
                    "Built-in scene name, .obj or .mgf file, or .toml scene file")
        ->required();
    addSceneLoadOptions(*sub, st->load);
    sub->add_option("--reference", st->reference,
                    "Reference as METHOD, METHOD:N (N elements per patch) or "
                    "METHOD:KEY=VALUE,... with method options by their long names; options "
                    "not named keep their defaults. Solved once and cached (see --cache-dir)")
        ->capture_default_str();
    sub->add_option("--sample", st->sample,
                    "How both solutions are sampled at the common points: flat (element "
                    "values) or smooth (interpolated vertex values)")
        ->check(CLI::IsMember({"flat", "smooth"}))
        ->capture_default_str();
    sub->add_option("-o,--out", st->out,
                    "Output folder, written atomically; default out/<scene name>-compare");
    sub->add_option("--resolution", st->resolution,
                    "Size WIDTHxHEIGHT or N of the images reference.exr and method.exr and of "
                    "their relative difference compare_diff.png; default the scene camera's, "
                    "else 512x512")
        ->check(kResolution);
    addMethodOptions(*sub, st->method);
    addRunOptions(*sub, st->run);
    addCacheOptions(*sub, st->cache);
    return {sub, [st, sub] { return runCompare(*sub, *st); }};
}

}  // namespace hrad::cli
