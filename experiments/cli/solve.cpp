// `hrad solve`: load a scene, run one method, write mesh.vtp, images,
// stats.json (and a .pvd series) atomically into the output folder.
#include <hrad/evaluation/reference_error.h>
#include "commands.h"
#include "method_reference.h"
#include "solution_image.h"
#include "texture_output.h"

#include <hrad/core/compute_arena.h>
#include <hrad/core/difference_image.h>
#include <hrad/core/error.h>
#include <hrad/core/image.h>
#include <hrad/core/log.h>
#include <hrad/core/output_dir.h>
#include <hrad/core/peak_memory.h>
#include <hrad/core/phase_timer.h>
#include <hrad/core/render.h>
#include <hrad/core/visibility.h>
#include <hrad/core/vtk_io.h>
#include <hrad/evaluation/error_metrics.h>
#include <hrad/evaluation/image_error.h>
#include <hrad/solvers/path_reference.h>

#include <sstream>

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
using namespace hrad::solvers;

namespace {

/// Options of the output side of `hrad solve` (the method's are in MethodOptions).
struct OutputOptions {
    std::string out;  ///< empty: out/<scene name>-<method>
    std::string render = "smooth";
    std::string resolution;  ///< "WxH" or "N"; empty: the camera's
    int spp = 4;
    int edgeSpp = 64;
    double exposure = 1.0;
    std::string toneMap = "clamp";
    bool pfm = false;
    std::uint64_t pvdEvery = 0;
    std::string reference;        ///< CSV from `hrad reference` or METHOD:...; empty: none
    std::string referencePoints;  ///< points of a meshed reference; empty: 16 per patch
    double boundaryDistance = 0.01;
    CacheOptions cache;
    std::string referenceImage;  ///< EXR/PFM to compare the rendered image with
    TextureOutputOptions texture;
};

struct SolveState {
    std::string scene;
    SceneLoadOptions load;
    MethodOptions method;
    RunOptions run;
    OutputOptions output;
};

std::string defaultOutName(const std::string& scene, const std::string& method) {
    std::string stem = std::filesystem::path(scene).stem().string();
    if (stem.empty()) stem = "scene";
    return (std::filesystem::path("out") / (stem + "-" + method)).string();
}

nlohmann::json colorJson(Color c) {
    return {c.x, c.y, c.z};
}

nlohmann::json sceneJson(const Scene& s, const std::string& source) {
    int emitters = 0;
    for (const Patch& p : s.patches) emitters += s.material(p).isEmitter();
    const Bounds3 b = s.bounds();
    return {{"source", source},
            {"files", s.files},
            {"patches", s.patches.size()},
            {"materials", s.materials.size()},
            {"emitters", emitters},
            {"diameter", s.diameter()},
            {"bounds", {{"min", colorJson(b.lo)}, {"max", colorJson(b.hi)}}},
            {"emitted_power", colorJson(s.emittedPower())},
            {"objects", s.groups},
            {"warnings", s.warnings}};
}

/// A .pvd series of snapshots written into the output folder as they come.
class Series {
  public:
    Series(OutputDir& out, const Scene& scene, std::uint64_t every)
        : out_(out), scene_(scene), every_(every) {}

    void onSnapshot(const MeshSolution& snap, std::uint64_t step) {
        last_ = snap;
        lastStep_ = step;
        if (step % every_ == 0) write(snap, step);
    }
    /// Write the final state if the last snapshot was not written, and the .pvd.
    void finish(const MeshSolution& final) {
        if (!last_)
            write(final, written_.empty() ? 0 : written_.back().first + 1);
        else if (written_.empty() || written_.back().first != double(lastStep_))
            write(*last_, lastStep_);
        writePvd(out_.file("progressive.pvd"), written_);
    }
    std::size_t size() const { return written_.size(); }

  private:
    void write(const MeshSolution& s, std::uint64_t step) {
        const std::string name = fmt::format("steps/step_{:04d}.vtp", step);
        writeVtp(out_.file(name), toPolyData(scene_, s));
        if (!written_.empty() && written_.back().second == name) return;
        written_.emplace_back(double(step), name);
    }
    OutputDir& out_;
    const Scene& scene_;
    std::uint64_t every_;
    std::optional<MeshSolution> last_;
    std::uint64_t lastStep_ = 0;
    std::vector<std::pair<double, std::string>> written_;
};

/// A file named by option `key` in a scene file's [options] is relative to
/// the scene file, as its meshes are (a meshed reference METHOD:... stays).
void resolveFromScene(std::string& value, const std::string& key,
                      const std::vector<std::string>& fromScene, const std::string& sceneArg) {
    namespace fs = std::filesystem;
    if (value.empty() || std::find(fromScene.begin(), fromScene.end(), key) == fromScene.end())
        return;
    const fs::path given(value);
    if (given.is_absolute()) return;
    const fs::path inScene = fs::path(sceneArg).parent_path() / given;
    std::error_code ec;
    if (key == "reference" && isMethodReference(value) && !fs::exists(inScene, ec)) return;
    value = inScene.lexically_normal().string();
}

/// The --reference-image, read and checked against the rendering's size
/// before anything is solved; none without the option.
std::optional<Image> readReferenceImage(const Scene& scene, const OutputOptions& o) {
    if (o.referenceImage.empty()) return std::nullopt;
    if (o.render == "none")
        throw Error("--reference-image needs a rendered image (not --render none)");
    Image ref = readImage(o.referenceImage);
    const Camera cam = solutionCamera(scene, o.resolution);
    if (cam.width != ref.width || cam.height != ref.height)
        throw Error(fmt::format(
            "--reference-image {}: {} x {} pixels, the image would be {} x {} (set "
            "--resolution {}x{})",
            o.referenceImage, ref.width, ref.height, cam.width, cam.height, ref.width, ref.height));
    return ref;
}

/// mesh.vtp and the method's other files, each with the run's metadata in
/// its FieldData (for ParaView's spreadsheet view and for scripts that meet
/// a file alone).
void writeMeshFiles(OutputDir& out, const Scene& scene, const MethodResult& result,
                    const std::vector<std::pair<std::string, std::string>>& runInfo,
                    const ProgressCallback& progress) {
    auto withInfo = [&](PolyData pd) {
        pd.fieldData.insert(pd.fieldData.end(), runInfo.begin(), runInfo.end());
        return pd;
    };
    const MeshSolution& leaves = result.solution;
    std::uint64_t cells = leaves.size();
    if (result.links) cells += result.links->cellCount();
    if (result.display) cells += result.display->size();
    for (const auto& [name, data] : result.extraFiles) cells += data.cellCount();
    ProgressReporter report(progress, "writing output", cells, "cells");
    writeVtp(out.file("mesh.vtp"), withInfo(toPolyData(scene, leaves)), &report);
    if (result.links) writeVtp(out.file("links.vtp"), withInfo(*result.links), &report);
    if (result.display)
        writeVtp(out.file("dm_mesh.vtp"), withInfo(toPolyData(scene, *result.display)), &report);
    for (const auto& [name, data] : result.extraFiles)
        writeVtp(out.file(name), withInfo(data), &report);
    if (result.highOrder) {
        LagrangeMesh ho = *result.highOrder;
        ho.fieldData.insert(ho.fieldData.end(), runInfo.begin(), runInfo.end());
        writeLagrangeVtu(out.file("mesh_ho.vtu"), ho);
    }
}

/// What rendering adds to stats.json: image, and image_error with a
/// reference image.
struct RenderedImage {
    nlohmann::json image;
    nlohmann::json imageError;
    std::optional<ToneMapping> toneMapping;  ///< image.png's, for the texture pages
};

/// Render the scene shaded by `shade` (timed as "render"), write image.png, image.exr
/// (image.pfm) and, against a reference image, image_diff.png (timed as
/// "output").
RenderedImage renderImages(PhaseTimer& timer, OutputDir& out, const Visibility& vis,
                           const Scene& scene, const ShadeFn& shade, const OutputOptions& o,
                           const std::string& method, const std::optional<Image>& reference) {
    timer.start("render");
    const Camera cam = solutionCamera(scene, o.resolution);
    log().info("rendering {} x {}, {} samples per pixel", cam.width, cam.height, o.spp);
    RenderSettings settings;
    settings.spp = o.spp;
    settings.edgeSpp = o.edgeSpp;
    settings.toneMapping.op = *parseToneMap(o.toneMap);
    settings.toneMapping.exposure =
        o.exposure > 0.0 ? o.exposure : automaticExposure(renderImage(vis, cam, shade, 1));
    const Rendering r = render(vis, cam, shade, settings);
    const Image& img = r.radiance;
    RenderedImage j;
    if (reference) {
        j.imageError = imageError(img, *reference).toJson();
        j.imageError["reference"] = o.referenceImage;
        j.imageError["difference_image"] = {
            {"file", "image_diff.png"},
            {"range", writeRelativeDifferencePng(out.file("image_diff.png"), img, *reference)}};
    }
    const std::string toneMap(toneMapName(settings.toneMapping.op));
    const int edgeSpp = std::max(settings.edgeSpp, settings.spp);
    j.image = {{"width", img.width},
               {"height", img.height},
               {"render", o.render},
               {"display", o.texture.display},
               {"spp", settings.spp},
               {"edge_spp", edgeSpp},
               {"edge_pixels", r.edgePixels},
               {"tone_map", toneMap},
               {"exposure", settings.toneMapping.exposure},
               {"exposure_automatic", o.exposure <= 0.0},
               {"png_encoding", "sRGB (IEC 61966-2-1), 8 bits"}};
    j.toneMapping = settings.toneMapping;
    timer.start("output");
    writeDisplayPng(out.file("image.png"), r.display);
    writeExr(out.file("image.exr"), img,
             {{"hrad:version", HRAD_VERSION},
              {"hrad:method", method},
              {"hrad:units", "radiance (linear RGB, B/pi)"},
              {"hrad:pngToneMap", toneMap},
              {"hrad:pngExposure", fmt::format("{}", settings.toneMapping.exposure)},
              {"hrad:spp", fmt::format("{} ({} on edges)", settings.spp, edgeSpp)}});
    if (o.pfm) writePfm(out.file("image.pfm"), img);
    return j;
}

/// The summary on stdout.
void printSummary(const std::string& method, const MeshSolution& leaves, const MeshSolution& sol,
                  std::uint64_t rays, double seconds, const OutputOptions& o,
                  const nlohmann::json& referenceError, const nlohmann::json& imageErrorJson,
                  const std::string& target) {
    const Convergence& c = sol.convergence;
    std::printf("hrad solve: %s, %zu elements, %llu rays, %.3f s\n", method.c_str(), leaves.size(),
                static_cast<unsigned long long>(rays), seconds);
    std::string conv;
    if (!std::isnan(c.residual)) conv += fmt::format("residual {:.3g}", c.residual);
    if (!std::isnan(c.unshotFraction))
        conv += fmt::format("{}unshot {:.3g}", conv.empty() ? "" : ", ", c.unshotFraction);
    if (!std::isnan(c.relativeImbalance))
        conv +=
            fmt::format("{}energy imbalance {:.3g}", conv.empty() ? "" : ", ", c.relativeImbalance);
    if (!conv.empty()) std::printf("  %s\n", conv.c_str());
    // A norm is null where it is undefined (compareWithReference warned).
    auto norm = [](const nlohmann::json& x) {
        return x.is_number() ? fmt::format("{:.4g}", x.get<double>()) : std::string("undefined");
    };
    if (!referenceError.is_null()) {
        // A polynomial basis adds its own field at the points (the leaf's
        // polynomial at each, not the vertex average).
        std::string basis;
        if (referenceError.contains("basis_non_emitting"))
            basis = fmt::format(", basis field {}",
                                norm(referenceError["basis_non_emitting"]["luminance"]["l2"]));
        std::printf(
            "  relative L2 against %s (luminance; non-emitting surfaces): cells %s, vertices "
            "%s (mean signed %s)%s\n",
            o.reference.c_str(),
            norm(referenceError["cell_non_emitting"]["luminance"]["l2"]).c_str(),
            norm(referenceError["vertex_non_emitting"]["luminance"]["l2"]).c_str(),
            norm(referenceError["vertex_non_emitting"]["luminance"]["mean_signed"]).c_str(),
            basis.c_str());
    }
    if (!imageErrorJson.is_null())
        std::printf("  relative RMSE of the image against %s: %.4g\n", o.referenceImage.c_str(),
                    imageErrorJson["relative_rmse"].get<double>());
    std::printf("  output: %s\n", target.c_str());
}

int solveLoaded(CLI::App& app, SolveState& st, const SolveHooks& hooks, PhaseTimer& timer,
                const SceneSource& src, const std::vector<std::string>& fromScene,
                bool hoDepthGiven, std::size_t nThreads);

int runSolve(CLI::App& app, SolveState& st, const SolveHooks& hooks) {
    std::optional<tbb::global_control> threads;
    PhaseTimer timer;

    timer.start("load");
    setQuiet(st.run.quiet);
    const SceneSource loaded = hooks.source ? SceneSource{} : loadSceneSource(st.scene, st.load);
    const SceneSource& src = hooks.source ? *hooks.source : loaded;
    // Before the scene file's [options]: a depth given there is kept for the
    // display the file sets, which the command line may override.
    const CLI::Option* hoDepth = app.get_option_no_throw("--higher-order-depth");
    const bool hoDepthGiven = hoDepth != nullptr && hoDepth->count() > 0;
    const std::vector<std::string> fromScene = applySceneOptions(app, src, st.scene);
    resolveFromScene(st.output.reference, "reference", fromScene, st.scene);
    resolveFromScene(st.output.referencePoints, "reference-points", fromScene, st.scene);
    resolveFromScene(st.output.referenceImage, "reference-image", fromScene, st.scene);
    setQuiet(st.run.quiet);
    st.run.threads = capThreads(st.run.threads, threadsSource(fromScene));
    if (st.run.threads > 0)
        threads.emplace(tbb::global_control::max_allowed_parallelism, std::size_t(st.run.threads));
    const std::size_t nThreads =
        tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism);
    // The rest in hrad's one arena (compute_arena.h), the visibility's BVH
    // build and the rendering included, so that no stage waits for a worker
    // to leave another arena.
    return computeArena(st.run.threads).execute([&] {
        return solveLoaded(app, st, hooks, timer, src, fromScene, hoDepthGiven, nThreads);
    });
}

/// runSolve once the scene is loaded and the thread count set.
int solveLoaded(CLI::App& app, SolveState& st, const SolveHooks& hooks, PhaseTimer& timer,
                const SceneSource& src, const std::vector<std::string>& fromScene,
                bool hoDepthGiven, std::size_t nThreads) {
    const Scene& scene = src.scene;
    int emitters = 0;
    for (const Patch& p : scene.patches) emitters += scene.material(p).isEmitter();
    log().info("scene {}: {} patches, {} emitters, diameter {:.6g}", st.scene, scene.patches.size(),
               emitters, scene.diameter());

    if (st.output.render == "none" && st.output.texture.display != "vertex")
        throw Error(fmt::format("--display {} needs a rendered image (not --render none)",
                                st.output.texture.display));
    if (hoDepthGiven && st.output.texture.display != "higher-order")
        throw Error(fmt::format("--higher-order-depth sets the cut shown by --display "
                                "higher-order; it has no effect with --display {}",
                                st.output.texture.display));
    {
        // Conflicts of options alone, refused before the solve.
        const TextureOutputOptions& tx = st.output.texture;
        const bool hierarchical =
            st.method.method == "hierarchical" || st.method.method == "hierarchical-dm";
        const bool polynomial =
            hierarchical && st.method.hierarchy.basis != hierarchy::ElementBasis::Constant;
        if (tx.textureSource == "basis" && tx.display != "texture" && tx.display != "auto" &&
            !tx.textures)
            throw Error(fmt::format("--texture-source sets what the radiosity textures sample; "
                                    "--display {} without --textures has none",
                                    tx.display));
        if (!polynomial && (tx.display == "higher-order" || tx.textureSource == "basis"))
            throw Error(fmt::format("{} needs a non-constant --basis of --method hierarchical or "
                                    "hierarchical-dm",
                                    tx.display == "higher-order" ? "--display higher-order"
                                                                 : "--texture-source basis"));
        if (hoDepthGiven && tx.higherOrderDepth >= 0 && st.method.method == "hierarchical-dm")
            throw Error(fmt::format("--higher-order-depth {}: --method hierarchical-dm shows its "
                                    "leaves only (-1); the coarser cuts are --method "
                                    "hierarchical's",
                                    tx.higherOrderDepth));
        if (!hierarchical && st.method.hierarchy.basis != hierarchy::ElementBasis::Constant)
            log().warn("--basis {} has no effect with --method {}: its elements are constant",
                       toString(st.method.hierarchy.basis), st.method.method);
    }
    const std::optional<Image> referenceImage = readReferenceImage(scene, st.output);

    const std::string target =
        st.output.out.empty() ? defaultOutName(st.scene, st.method.method) : st.output.out;
    if ((hooks.onSolved || hooks.solved) && st.output.pvdEvery > 0)
        throw Error("--pvd-every: a snapshot series is written by `hrad solve` alone");
    std::optional<OutputDir> out;
    if (!hooks.onSolved) out.emplace(target);

    timer.start("visibility");
    const Visibility vis(scene);

    std::optional<Series> series;
    Snapshot snapshot;
    if (st.output.pvdEvery > 0) {
        series.emplace(*out, scene, st.output.pvdEvery);
        if (st.method.method == "uniform")
            log().warn(
                "--pvd-every: method uniform has no intermediate states; the series "
                "holds the final solution only");
        else
            snapshot = [&](const MeshSolution& s, std::uint64_t step) {
                series->onSnapshot(s, step);
            };
    }

    const ProgressCallback progress = hooks.progress ? hooks.progress : logProgress();
    MethodResult result;
    if (hooks.solved) {
        timer.add("solve", hooks.solved->seconds);
        timer.start("output");
        result = hooks.solved->result;
    } else {
        timer.start("solve");
        log().info("solving with method {}", st.method.method);
        st.method.threads = st.run.threads;
        // The coarser cuts of a Galerkin basis's trees are candidates of
        // --display auto, and the cut --display higher-order shows at a
        // --higher-order-depth of 0 or more.
        const TextureOutputOptions& shownAs = st.output.texture;
        st.method.hierarchy.coarserCuts =
            shownAs.display == "auto" ||
            (shownAs.display == "higher-order" && shownAs.higherOrderDepth >= 0);
        st.method.snapshotEvery = st.output.pvdEvery;
        result = runMethod(st.method, scene, vis, snapshot, progress);
    }
    MeshSolution& leaves = result.solution;
    if (leaves.vertexRadiosity.size() != leaves.vertices.size())
        leaves.reconstructVertexRadiosity();
    MeshSolution& sol = result.evaluated();
    const std::uint64_t priorRays = hooks.solved ? hooks.solved->rays : 0;
    const std::uint64_t solveRays = hooks.solved ? priorRays : vis.raysCast();
    const nlohmann::json options = parametersJson(app, fromScene, optionValues(st.method, st.run));
    if (hooks.onSolved) {
        timer.stop();
        hooks.onSolved({std::move(result), solveRays, timer.seconds("solve"), options});
        return 0;
    }

    timer.start("output");
    writeMeshFiles(*out, scene, result,
                   {{"hrad_version", std::string(HRAD_VERSION)},
                    {"method", st.method.method},
                    {"scene", st.scene},
                    {"command", nlohmann::json(commandLine()).dump()},
                    {"options", options.dump()}},
                   progress);
    if (series) series->finish(leaves);

    nlohmann::json referenceError;
    if (!st.output.reference.empty()) {
        timer.start("reference");
        const ReferenceInput in =
            isMethodReference(st.output.reference)
                ? referenceFromMethod(scene, vis, st.output.reference, st.output.referencePoints,
                                      st.output.cache, st.run.threads)
                : referenceFromCsv(scene, st.output.reference);
        if (!isMethodReference(st.output.reference) && !st.output.referencePoints.empty())
            log().warn("--reference-points is for a meshed reference; the points of {} are used",
                       st.output.reference);
        referenceError =
            compareWithReference(scene, sol, in, st.output.boundaryDistance, *out,
                                 result.highOrder ? &*result.highOrder : nullptr);
        timer.start("output");
    }

    // The display per patch (vertex colours, textures) and textured/.
    std::optional<SolutionField> field;
    std::optional<TextureOutput> textures;
    if (st.output.render != "none" || st.output.texture.textures) {
        timer.start("textures");
        field.emplace(scene, sol);
        // Higher-order candidates: mesh_ho.vtu's cells and the coarser cuts.
        std::vector<const LagrangeMesh*> ho;
        if (result.highOrder) ho.push_back(&*result.highOrder);
        for (const LagrangeMesh& m : result.coarserHighOrder) ho.push_back(&m);
        textures.emplace(scene, sol, *field, st.output.render != "flat", st.output.texture, ho);
        timer.start("output");
    }

    RenderedImage rendered;
    if (st.output.render != "none") {
        const ShadeFn shade = textures->shade(solutionShade(*field, st.output.render == "smooth"));
        rendered = renderImages(timer, *out, vis, scene, shade, st.output, st.method.method,
                                referenceImage);
    }
    if (textures && st.output.texture.textures) {
        // The pages' PNGs through image.png's tone map.
        ToneMapping tm{*parseToneMap(st.output.toneMap), st.output.exposure};
        if (rendered.toneMapping)
            tm = *rendered.toneMapping;
        else if (st.output.exposure <= 0.0)
            tm.exposure = textures->automaticExposure();
        textures->write(*out, tm);
    }
    timer.stop();

    // stats.json: the method's own stats, with the run's on top.
    nlohmann::json stats = sol.stats.is_object() ? sol.stats : nlohmann::json::object();
    nlohmann::json mine = {
        {"version", HRAD_VERSION},
        {"command", commandLine()},
        {"method", st.method.method},
        {"scene", sceneJson(scene, st.scene)},
        {"elements", leaves.size()},
        {"vertices", leaves.vertices.size()},
        {"rays_total", vis.raysCast() + priorRays},
        {"rays_solve", solveRays},
        {"phases", timer.toJson()},
        {"peak_memory_bytes", peakMemoryBytes()},
        {"threads", nThreads},
        {"options", options},
        {"output", std::filesystem::absolute(target).lexically_normal().string()},
    };
    if (series) mine["pvd_steps"] = series->size();
    if (result.display) {
        mine["display_elements"] = result.display->size();
        mine["display_vertices"] = result.display->vertices.size();
    }
    if (!referenceError.is_null()) mine["reference_error"] = referenceError;
    if (!rendered.image.is_null()) mine["image"] = rendered.image;
    if (textures) {
        mine["display"] = textures->displayJson();
        if (const nlohmann::json t = textures->texturesJson(); !t.is_null()) mine["textures"] = t;
    }
    if (!rendered.imageError.is_null()) mine["image_error"] = rendered.imageError;
    stats.merge_patch(mine);
    writeTextFile(out->file("stats.json"), stats.dump(2) + "\n");

    out->commit();
    if (hooks.solved) return 0;  // the caller holds the numbers of the summary

    printSummary(st.method.method, leaves, sol, vis.raysCast(), timer.seconds("total"), st.output,
                 referenceError, rendered.imageError, target);
    return 0;
}

/// The `solve` subcommand of `app`, its options stored in `st`.
CLI::App* declareSolve(CLI::App& app, SolveState* st) {
    CLI::App* sub = app.add_subcommand(
        "solve",
        "Solve a scene with one method and write mesh.vtp, image.png, image.exr, "
        "stats.json (links.vtp for the hierarchical methods; dm_mesh.vtp and "
        "discontinuities.vtp for hierarchical-dm) into the output folder");
    sub->add_option("scene", st->scene,
                    "Built-in scene name (cornell, furnace), an .obj, .mgf or Assimp (.ply, ...) "
                    "file, or a .toml scene file (its [options] table sets defaults for the "
                    "options below)")
        ->required();
    addSceneLoadOptions(*sub, st->load);
    addMethodOptions(*sub, st->method);

    const std::string og = "Output";
    sub->add_option("-o,--out", st->output.out,
                    "Output folder, written atomically (nothing half-written on failure); "
                    "default out/<scene name>-<method>")
        ->group(og);
    sub->add_option("--render", st->output.render,
                    "Image reconstruction: smooth (mean value interpolation of vertex "
                    "radiosity), flat (element radiosity), none (no image)")
        ->check(CLI::IsMember({"smooth", "flat", "none"}))
        ->capture_default_str()
        ->group(og);
    sub->add_option("--resolution", st->output.resolution,
                    "Image size WIDTHxHEIGHT or N (square); default the scene camera's, else "
                    "512x512")
        ->check(kResolution)
        ->group(og);
    sub->add_option("--spp", st->output.spp,
                    "Rays per pixel, stratified (1 = the pixel centre; deterministic)")
        ->check(finiteNumber(1, 4096))
        ->capture_default_str()
        ->group(og);
    sub->add_option("--edge-spp", st->output.edgeSpp,
                    "Rays per pixel where the first spp rays differ by more than 2/255 after "
                    "tone mapping (edges, e.g. of the light); <= spp = off")
        ->check(finiteNumber(1, 4096))
        ->capture_default_str()
        ->group(og);
    sub->add_option("--exposure", st->output.exposure,
                    "PNG exposure: a scale on radiance before the tone map (1 shows radiance 1 "
                    "as white); 0 = automatic (99th percentile luminance to 0.9). Recorded in "
                    "stats.json (image) and the EXR header; the EXR itself is never scaled")
        ->check(nonNegativeNumber())
        ->capture_default_str()
        ->group(og);
    sub->add_option("--tone-map", st->output.toneMap,
                    "PNG tone map: clamp (linear, clipped at 1), reinhard (L/(1+L) on "
                    "luminance, Reinhard et al. 2002), aces (filmic, Narkowicz 2015's ACES fit)")
        ->check(CLI::IsMember({"clamp", "reinhard", "aces"}))
        ->capture_default_str()
        ->group(og);
    sub->add_flag("--pfm", st->output.pfm, "Also write image.pfm (linear, float32)")->group(og);
    addTextureOptions(*sub, st->output.texture);
    sub->add_option("--pvd-every", st->output.pvdEvery,
                    "Write steps/step_NNNN.vtp every K shots (progressive) or passes "
                    "(adaptive), and progressive.pvd listing them; 0 = off")
        ->check(nonNegativeNumber())
        ->capture_default_str()
        ->group(og);
    const std::string rg = "Reference";
    sub->add_option("--reference", st->output.reference,
                    "Reference CSV from `hrad reference`, or a meshed reference METHOD[:N] or "
                    "METHOD:KEY=VALUE,... (e.g. uniform:max-edge-relative=0.01; solved once, "
                    "cached): report relative L1/L2/max errors of the element and vertex "
                    "values at its points in stats.json (reference_error) and write points.csv")
        ->group(rg);
    sub->add_option("--reference-points", st->output.referencePoints,
                    "Points (CSV x,y,z,nx,ny,nz) at which a meshed reference is compared; "
                    "default 16 stratified points per patch, seed 1")
        ->group(rg);
    sub->add_option("--boundary-distance", st->output.boundaryDistance,
                    "Points within this fraction of the scene diameter of a discontinuity "
                    "segment (D0, D1, D2) count as near a shadow boundary "
                    "(reference_error.*_near_boundaries); 0 = not computed")
        ->check(nonNegativeNumber())
        ->capture_default_str()
        ->group(rg);
    sub->add_option("--reference-image", st->output.referenceImage,
                    "Reference image (.exr or .pfm, linear) of the same size as the rendering: "
                    "write its relative RMSE and norms into stats.json (image_error) and the "
                    "relative difference as a false-colour image_diff.png")
        ->group(rg);
    addCacheOptions(*sub, st->output.cache);
    addRunOptions(*sub, st->run);
    sub->footer(
        "stats.json holds the method's statistics (rays, iterations, residual, energy "
        "balance, its timings) and: version, command, method, scene {source, files, patches, "
        "materials, emitters, diameter, bounds, emitted_power, warnings}, elements, vertices, "
        "rays_total, rays_solve, phases {load, visibility, solve, output, textures, render, total: "
        "seconds}, peak_memory_bytes, threads, options {option: {value, source}}, output; "
        "unless --render none: image {width, height, render, display, spp, edge_spp, "
        "edge_pixels, tone_map, exposure, exposure_automatic, png_encoding}, display {mode, "
        "cost_model, patches {vertex, texture, higher_order}, triangles, texels, texel_cost, "
        "cost, max_error, modes, texture_levels, tolerance, texel_size, texture_gutter}; "
        "with --textures: textures {folder, pages, page_width, page_heights, texels, "
        "texel_size, texel_size_absolute, gutter, files}; "
        "with --reference: reference_error {file, cell, vertex, cell_non_emitting, "
        "vertex_non_emitting, near_boundaries {distance, distance_relative, segments, "
        "segments_by_order, points}, cell_near_boundaries, vertex_near_boundaries, "
        "with a polynomial --basis basis, basis_non_emitting, basis_near_boundaries (the "
        "leaf's own polynomial at each point), method_reference}; with --reference-image: image_error {width, height, rmse, "
        "relative_rmse, norms, reference, difference_image {file, range}}.");
    return sub;
}

}  // namespace

Command addSolveCommand(CLI::App& app) {
    auto st = std::make_shared<SolveState>();
    CLI::App* sub = declareSolve(app, st.get());
    return {sub, [st, sub] { return runSolve(*sub, *st, SolveHooks{}); }};
}

int runSolveCommand(std::vector<std::string> args, const SolveHooks& hooks) {
    CLI::App app{"", "hrad"};
    SolveState st;
    CLI::App* sub = declareSolve(app, &st);
    args.insert(args.begin(), "solve");
    std::reverse(args.begin(), args.end());  // CLI11 takes a vector last argument first
    try {
        app.parse(args);
    } catch (const CLI::ParseError& e) {
        const std::string unknown = unknownOptionMessage(*sub);
        throw UsageError(unknown.empty() ? e.what() : unknown);
    }
    return runSolve(*sub, st, hooks);
}

}  // namespace hrad::cli
