// Method options, the [options] table of scene files, and the one dispatch
// from a method name to the library call that runs it.
#include "commands.h"

#include <hrad/core/error.h>
#include <hrad/core/log.h>
#include <hrad/core/visibility.h>
#include <hrad/solvers/uniform_method.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>

namespace hrad::cli {

const std::vector<std::string>& methodNames() {
    static const std::vector<std::string> names = {"uniform", "progressive", "adaptive",
                                                   "hierarchical", "hierarchical-dm"};
    return names;
}

void addMethodOptions(CLI::App& app, MethodOptions& o) {
    app.add_option("--method", o.method,
                   "Radiosity method: uniform (stored form-factor matrix and a gathering "
                   "solver), progressive (shooting, Cohen et al. 1988), adaptive "
                   "(substructuring, Cohen et al. 1986), hierarchical (Hanrahan et al. 1991 with "
                   "the error bounds of Lischinski et al. 1994), hierarchical-dm (the hierarchy on "
                   "a discontinuity mesh with a final gather, "
                   "Lischinski et al. 1993)")
        ->check(CLI::IsMember(methodNames()))
        ->capture_default_str()
        ->group("Method");

    const std::string mesh = "Mesh (uniform, progressive; the coarse mesh of adaptive)";
    app.add_option("--elements-per-patch", o.elementsPerPatch,
                   "Target elements per patch when no edge length is given; 0 = the "
                   "method's default (16; 4 for the adaptive coarse mesh)")
        ->check(CLI::NonNegativeNumber)
        ->capture_default_str()
        ->group(mesh);
    app.add_option("--max-edge", o.maxEdge,
                   "Largest element edge in scene units; overrides --max-edge-relative; "
                   "0 = unset")
        ->check(CLI::NonNegativeNumber)
        ->capture_default_str()
        ->group(mesh);
    app.add_option("--max-edge-relative", o.maxEdgeRelative,
                   "Largest element edge as a fraction of the scene diameter; 0 = unset")
        ->check(CLI::NonNegativeNumber)
        ->capture_default_str()
        ->group(mesh);

    const std::string ff = "Form factors";
    app.add_option("--form-factor", o.formFactor,
                   "Form-factor method of the uniform matrix: quadrature (Lambert's formula "
                   "by Gauss quadrature, times a shadow-ray visible fraction) or hemicube "
                   "(Cohen and Greenberg 1985)")
        ->check(CLI::IsMember({"quadrature", "hemicube"}))
        ->capture_default_str()
        ->group(ff);
    app.add_option("--quadrature-order", o.quadratureOrder,
                   "Gauss points per axis on the receiver (uniform, progressive, adaptive)")
        ->check(CLI::Range(1, 16))
        ->capture_default_str()
        ->group(ff);
    app.add_option("--shadow-rays", o.shadowRays,
                   "Stratified shadow rays per element pair; 0 ignores occlusion")
        ->check(CLI::Range(0, 1 << 20))
        ->capture_default_str()
        ->group(ff);
    app.add_option("--hemicube-resolution", o.hemicubeResolution,
                   "Pixels along the hemicube's top face (--form-factor hemicube)")
        ->check(CLI::Range(2, 8192))
        ->capture_default_str()
        ->group(ff);
    app.add_option("--max-memory", o.memoryLimitGiB,
                   "Refuse, before computing, form-factor storage above this many GiB")
        ->check(CLI::PositiveNumber)
        ->capture_default_str()
        ->group(ff);

    const std::string sv = "Solver";
    app.add_option("--solver", o.solver,
                   "Solver of the uniform method: direct (dense LU), jacobi, gauss-seidel, "
                   "southwell (Cohen and Wallace 1993, ch. 5)")
        ->check(CLI::IsMember({"direct", "jacobi", "gauss-seidel", "southwell"}))
        ->capture_default_str()
        ->group(sv);
    app.add_option("--tolerance", o.tolerance,
                   "Convergence tolerance; 0 = the method's default: relative residual 1e-6 "
                   "(uniform, adaptive), unshot power fraction 1e-3 (progressive)")
        ->check(CLI::NonNegativeNumber)
        ->capture_default_str()
        ->group(sv);
    app.add_option("--max-iterations", o.maxIterations,
                   "Most solver sweeps (uniform; adaptive: per pass)")
        ->check(CLI::PositiveNumber)
        ->capture_default_str()
        ->group(sv);
    app.add_option("--direct-limit", o.directLimit,
                   "Largest element count the direct solver accepts")
        ->check(CLI::PositiveNumber)
        ->capture_default_str()
        ->group(sv);

    const std::string pr = "Progressive";
    app.add_option("--max-shots", o.maxShots, "Most shots of progressive refinement")
        ->check(CLI::PositiveNumber)
        ->capture_default_str()
        ->group(pr);
    app.add_flag("--no-ambient", o.noAmbient,
                 "Do not add the ambient term (Cohen et al. 1988) to the displayed "
                 "radiosity (default: added)")
        ->group(pr);

    const std::string ad = "Adaptive";
    app.add_option("--initial-levels", o.initialLevels,
                   "Quadtree levels below every coarse patch before the first solve")
        ->check(CLI::Range(0, 12))
        ->capture_default_str()
        ->group(ad);
    app.add_option("--max-levels", o.maxLevels, "Deepest quadtree level below a coarse patch")
        ->check(CLI::Range(0, 16))
        ->capture_default_str()
        ->group(ad);
    app.add_option("--threshold", o.threshold,
                   "Split an element whose luminance differs from a neighbour's by more than "
                   "this fraction of the mean luminance")
        ->check(CLI::PositiveNumber)
        ->capture_default_str()
        ->group(ad);
    app.add_option("--min-edge-relative", o.minEdgeRelative,
                   "Do not split elements whose longest edge is below this fraction of the "
                   "scene diameter")
        ->check(CLI::NonNegativeNumber)
        ->capture_default_str()
        ->group(ad);
    app.add_option("--max-elements", o.maxElements, "Element budget of the adaptive method")
        ->check(CLI::PositiveNumber)
        ->capture_default_str()
        ->group(ad);
    app.add_option("--max-passes", o.maxPasses,
                   fmt::format("Most solve-subdivide (adaptive) or refine-solve (hierarchical) "
                               "passes; 0 = the method's default (adaptive 8, hierarchical {})",
                               kHierarchicalDefaults.maxPasses))
        ->check(CLI::NonNegativeNumber)
        ->capture_default_str()
        ->group(ad);

    const std::string hi = "Hierarchical (Hanrahan, Salzman, Aupperle 1991)";
    app.add_option("--oracle", o.oracle,
                   "Link refinement oracle: f (form factor), bf (transported power), bounds "
                   "(error bounds, Lischinski et al. 1994)")
        ->check(CLI::IsMember({"f", "bf", "bounds"}, CLI::ignore_case))
        ->capture_default_str()
        ->group(hi);
    app.add_option("--bound-variant", o.boundVariant,
                   "Form-factor range of a link for the bounds oracle: estimated (tight) or "
                   "conservative (provable)")
        ->check(CLI::IsMember({"estimated", "conservative"}))
        ->capture_default_str()
        ->group(hi);
    app.add_option("--f-epsilon", o.fEpsilon, "F oracle threshold on the form factor")
        ->check(CLI::PositiveNumber)
        ->capture_default_str()
        ->group(hi);
    app.add_option("--bf-epsilon", o.bfEpsilon,
                   "BF oracle threshold, as a fraction of the emitted power")
        ->check(CLI::PositiveNumber)
        ->capture_default_str()
        ->group(hi);
    app.add_option("--bounds-epsilon", o.boundsEpsilon,
                   "Bounds oracle threshold, as a fraction of the emitted power")
        ->check(CLI::PositiveNumber)
        ->capture_default_str()
        ->group(hi);
    app.add_option("--oracle-upper-bound", o.oracleUpperBound,
                   "Weigh the bounds oracle's kernel range by the source's radiosity upper "
                   "bound, as Lischinski et al. 1994 do, instead of its radiosity (refines "
                   "more; costs a bounds solve per pass)")
        ->default_str(o.oracleUpperBound ? "true" : "false")
        ->group(hi);
    app.add_option("--min-area-relative", o.minAreaRelative,
                   "Smallest element that may be split, as a fraction of the squared scene "
                   "diameter")
        ->check(CLI::NonNegativeNumber)
        ->capture_default_str()
        ->group(hi);
    app.add_flag("--no-shaft-culling", o.noShaftCulling,
                 "Cast shadow rays even for links whose shaft no patch enters (default: "
                 "culled, Haines and Wallace 1994)")
        ->group(hi);
    app.add_option("--quadrature-depth", o.quadratureDepth,
                   "Most levels of adaptive receiver splitting in a link's form-factor "
                   "quadrature")
        ->check(CLI::Range(0, 20))
        ->capture_default_str()
        ->group(hi);
    app.add_option("--quadrature-tolerance", o.quadratureTolerance,
                   "Relative tolerance of a link's adaptive form-factor quadrature")
        ->check(CLI::PositiveNumber)
        ->capture_default_str()
        ->group(hi);
    app.add_option("--linear-push", o.linearPush,
                   "Push irradiance down the hierarchy as a linear function (gradient of each "
                   "fully visible link's form factor), not a constant")
        ->default_str(o.linearPush ? "true" : "false")
        ->group(hi);
    app.add_option("--final-gather", o.finalGather,
                   "Leaf radiosity of mesh.vtp from a final gather at each leaf's centroid (two "
                   "passes of exact point factors over the leaf's and its ancestors' links)")
        ->default_str(o.finalGather ? "true" : "false")
        ->group(hi);
    app.add_option("--final-gather-rays", o.finalGatherRays,
                   "Shadow rays per partially visible link in that final gather")
        ->check(CLI::PositiveNumber)
        ->capture_default_str()
        ->group(hi);
    app.add_option("--max-initial-links", o.maxInitialLinks,
                   "Refuse scenes with more candidate initial links (pairs of facing patches): "
                   "the initial linking is quadratic in the patch count")
        ->check(CLI::PositiveNumber)
        ->capture_default_str()
        ->group(hi);
    app.add_option("--max-links", o.maxLinks, "Stop with an error above this many links")
        ->check(CLI::PositiveNumber)
        ->capture_default_str()
        ->group(hi);
    app.add_option("--hierarchy-solver", o.hierarchySolver,
                   "Iteration between refinement passes: jacobi or gauss-seidel")
        ->check(CLI::IsMember({"jacobi", "gauss-seidel"}))
        ->capture_default_str()
        ->group(hi);
    app.add_flag("--solve-bounds", o.solveBounds,
                 "Also solve for radiosity bounds with the f and bf oracles (default: only "
                 "with bounds)")
        ->group(hi);
    app.add_option("--seed", o.seed, "Seed of the hierarchical shadow-ray sampling")
        ->capture_default_str()
        ->group(hi);

    const std::string dm = "Discontinuity meshing (hierarchical-dm)";
    app.add_option("--dm-mesh-size", o.dmMeshSize,
                   "Longest display-mesh edge after Delaunay refinement, relative to the scene "
                   "diameter; 0 = only the constrained triangulation of the segments")
        ->check(CLI::NonNegativeNumber)
        ->capture_default_str()
        ->group(dm);
    app.add_option("--gather-rays", o.gatherRays,
                   "Shadow rays per emitter at every display-mesh vertex in the final gather")
        ->check(CLI::PositiveNumber)
        ->capture_default_str()
        ->group(dm);
    app.add_option("--indirect-rays", o.indirectRays,
                   "Shadow rays from a display-mesh vertex to the source of each partially "
                   "visible link in the final gather of indirect light")
        ->check(CLI::PositiveNumber)
        ->capture_default_str()
        ->group(dm);
    app.add_flag("--no-dm-split", o.noDmSplit,
                 "Do not split the element trees along the discontinuities (final gather on the "
                 "display mesh only)")
        ->group(dm);
    app.add_option("--dm-max-emitters", o.dmMaxEmitters,
                   "Compute wedges for the k most powerful emitters only; 0 = all")
        ->check(CLI::NonNegativeNumber)
        ->capture_default_str()
        ->group(dm);
    app.add_option("--dm-min-occluder-edge", o.dmMinOccluderEdge,
                   "Occluder edges shorter than this fraction of the scene diameter cast no wedges")
        ->check(CLI::NonNegativeNumber)
        ->capture_default_str()
        ->group(dm);
    app.add_option("--dm-max-segments-per-patch", o.dmMaxSegmentsPerPatch,
                   "Keep at most this many D1/D2 segments per patch, the most significant first; "
                   "0 = no limit")
        ->check(CLI::NonNegativeNumber)
        ->capture_default_str()
        ->group(dm);
}

void addRunOptions(CLI::App& app, RunOptions& o) {
    app.add_option("--threads", o.threads, "Worker threads; 0 = all cores")
        ->check(CLI::NonNegativeNumber)
        ->capture_default_str()
        ->group("Run");
    app.add_flag("-q,--quiet", o.quiet, "No progress or warnings on stderr, errors only")
        ->group("Run");
}

std::vector<std::string> applySceneOptions(CLI::App& app, const SceneSource& src,
                                           const std::string& sceneArg) {
    std::vector<std::string> applied;
    for (const auto& [key, value] : src.options) {
        CLI::Option* opt = app.get_option_no_throw("--" + key);
        if (opt == nullptr || key == "help")
            throw InputError(sceneArg, 0,
                             fmt::format("[options]: unknown option '{}' (see `hrad {} --help`)",
                                         key, app.get_name()));
        if (opt->count() > 0) continue;  // the command line wins
        try {
            opt->add_result(value);
            opt->run_callback();
        } catch (const CLI::Error& e) {
            throw InputError(sceneArg, 0,
                             fmt::format("[options]: {} = '{}': {}", key, value, e.what()));
        }
        applied.push_back(key);
    }
    return applied;
}

namespace {

// A value as JSON: a number or boolean where the text is one, else a string.
nlohmann::json typedValue(const std::string& s) {
    if (s == "true") return true;
    if (s == "false") return false;
    if (!s.empty()) {
        char* end = nullptr;
        const double d = std::strtod(s.c_str(), &end);
        if (end && *end == '\0' && std::isfinite(d)) {
            if (d == std::floor(d) && std::abs(d) < 9e15 &&
                s.find_first_of(".eE") == std::string::npos)
                return std::int64_t(d);
            return d;
        }
    }
    return s;
}

}  // namespace

nlohmann::json parametersJson(const CLI::App& app, const std::vector<std::string>& fromScene) {
    nlohmann::json j = nlohmann::json::object();
    for (const CLI::Option* opt : app.get_options()) {
        std::string name = opt->get_single_name();
        if (name.empty() || name == "help" || name == "h") continue;
        nlohmann::json entry;
        std::string value;
        if (opt->count() > 0) {
            const auto& r = opt->results();
            for (std::size_t i = 0; i < r.size(); ++i) value += (i ? " " : "") + r[i];
            if (opt->get_type_size() == 0 && value.empty()) value = "true";
        } else {
            value = opt->get_default_str();
            if (opt->get_type_size() == 0 && value.empty()) value = "false";
        }
        const bool scene = std::find(fromScene.begin(), fromScene.end(), name) != fromScene.end();
        j[name] = {{"value", typedValue(value)},
                   {"source", opt->count() == 0 ? "default"
                              : scene           ? "scene file"
                                                : "command line"}};
    }
    return j;
}

ProgressCallback logProgress() {
    return progressDisplay();
}

namespace {

UniformMeshOptions meshOptions(const MethodOptions& o, int defaultPerPatch) {
    UniformMeshOptions m;
    m.elementsPerPatch = o.elementsPerPatch > 0 ? o.elementsPerPatch : defaultPerPatch;
    m.maxEdge = o.maxEdge;
    m.maxEdgeRelative = o.maxEdgeRelative;
    return m;
}

std::size_t memoryLimitBytes(const MethodOptions& o) {
    const double b = o.memoryLimitGiB * double(std::size_t(1) << 30);
    return b >= double(std::numeric_limits<std::size_t>::max())
               ? std::numeric_limits<std::size_t>::max()
               : std::size_t(b);
}

}  // namespace

MethodResult runMethod(const MethodOptions& o, const Scene& scene, const Visibility& vis,
                       const Snapshot& snapshot, const ProgressCallback& progress) {
    if (o.method == "uniform") {
        UniformMethodOptions u;
        u.mesh = meshOptions(o, 16);
        u.formFactors.method = parseFormFactorMethod(o.formFactor);
        u.formFactors.quadratureOrder = o.quadratureOrder;
        u.formFactors.shadowRays = o.shadowRays;
        u.formFactors.hemicubeResolution = o.hemicubeResolution;
        u.formFactors.memoryLimit = memoryLimitBytes(o);
        u.solver.kind = parseSolverKind(o.solver);
        if (o.tolerance > 0) u.solver.tolerance = o.tolerance;
        u.solver.maxIterations = o.maxIterations;
        u.solver.directLimit = o.directLimit;
        return {solveUniform(scene, vis, u, progress), {}, {}, {}};
    }
    if (o.method == "progressive") {
        ProgressiveMethodOptions p;
        p.mesh = meshOptions(o, 16);
        if (o.tolerance > 0) p.shooting.tolerance = o.tolerance;
        p.shooting.maxShots = o.maxShots;
        p.shooting.ambient = !o.noAmbient;
        p.shooting.quadratureOrder = o.quadratureOrder;
        p.shooting.shadowRays = o.shadowRays;
        p.shooting.callbackEvery = snapshot ? o.snapshotEvery : 0;
        return {solveProgressive(scene, vis, p, snapshot, progress), {}, {}, {}};
    }
    if (o.method == "adaptive") {
        AdaptiveOptions a;
        a.coarse = meshOptions(o, 4);
        a.initialLevels = o.initialLevels;
        a.maxLevels = o.maxLevels;
        a.threshold = o.threshold;
        a.minEdgeRelative = o.minEdgeRelative;
        a.maxElements = o.maxElements;
        if (o.maxPasses > 0) a.maxPasses = o.maxPasses;
        a.quadratureOrder = o.quadratureOrder;
        a.shadowRays = o.shadowRays;
        if (o.tolerance > 0) a.tolerance = o.tolerance;
        a.maxIterations = o.maxIterations;
        a.memoryLimit = memoryLimitBytes(o);
        return {solveAdaptive(scene, vis, a, snapshot, progress), {}, {}, {}};
    }
    if (o.method == "hierarchical" || o.method == "hierarchical-dm")
        return runHierarchical(o, scene, vis, snapshot, progress);
    throw Error(fmt::format("unknown method '{}' (choose from {})", o.method,
                            fmt::join(methodNames(), ", ")));
}

double findNumber(const nlohmann::json& j, const std::vector<std::string>& keys) {
    if (!j.is_object()) return std::numeric_limits<double>::quiet_NaN();
    for (const std::string& k : keys) {
        auto it = j.find(k);
        if (it != j.end() && it->is_number()) return it->get<double>();
    }
    for (const auto& [k, v] : j.items()) {
        const double d = findNumber(v, keys);
        if (!std::isnan(d)) return d;
    }
    return std::numeric_limits<double>::quiet_NaN();
}

}  // namespace hrad::cli
