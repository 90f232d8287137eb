// The options of `hrad solve`'s methods and of every command that runs one,
// each declared once with its long name, default, unit, range and meaning.
#pragma once

#include "option_fields.h"

#include <hrad/hierarchy/hierarchical_dm.h>
#include <hrad/hierarchy/hierarchical_method.h>

#include <fmt/format.h>

#include <cstdint>
#include <string>
#include <vector>

namespace hrad::cli {

/// The hierarchical method's defaults, which the hierarchical options below
/// take so that the command line cannot drift from the library.
inline const HierarchicalOptions kHierarchicalDefaults{};
/// The defaults of the discontinuity-meshing options of `hierarchical-dm`.
inline const HierarchicalDMOptions kDMDefaults{};

/// Names accepted by --method, in the order shown by --help.
const std::vector<std::string>& methodNames();

/// Every option that selects or tunes a method, each declared once in
/// fields() with its long name, default, unit, range and meaning; --help,
/// scene files, stats.json, the reference-cache key and the README's table
/// derive from that list (option_fields.h).
struct MethodOptions {
    std::string method = "hierarchical-dm";

    int elementsPerPatch = 0;  ///< 0: the method's default (16; adaptive coarse mesh 4)
    double maxEdge = 0.0;
    double maxEdgeRelative = 0.0;

    std::string formFactor = "quadrature";
    int quadratureOrder = 3;
    int shadowRays = 16;
    int hemicubeResolution = 64;
    double memoryLimitGiB = 8.0;

    std::string solver = "gauss-seidel";
    double tolerance = 0.0;  ///< 0: the method's default
    int maxIterations = 1000;
    std::size_t directLimit = 6000;

    std::uint64_t maxShots = 100000;
    bool ambient = true;

    int initialLevels = 1;
    int maxLevels = 5;
    double threshold = 0.1;
    double minEdgeRelative = 0.0;
    std::size_t maxElements = 4000;
    int maxPasses = 0;  ///< 0: the method's default (adaptive 8, hierarchical: HierarchicalOptions)

    std::string oracle{toString(kHierarchicalDefaults.oracle)};
    std::string boundVariant{toString(kHierarchicalDefaults.bounds)};
    double fEpsilon = kHierarchicalDefaults.fEpsilon;
    double bfEpsilon = kHierarchicalDefaults.bfEpsilon;
    double boundsEpsilon = kHierarchicalDefaults.boundsEpsilon;
    bool oracleUpperBound = kHierarchicalDefaults.oracleUsesUpperBound;
    double minAreaRelative = kHierarchicalDefaults.minAreaRelative;
    bool shaftCulling = kHierarchicalDefaults.shaftCulling;
    int quadratureDepth = kHierarchicalDefaults.quadratureDepth;
    double quadratureTolerance = kHierarchicalDefaults.quadratureTolerance;
    std::size_t maxInitialLinks = kHierarchicalDefaults.maxInitialLinks;
    std::size_t maxLinks = kHierarchicalDefaults.maxLinks;
    bool linearPush = kHierarchicalDefaults.linearPush;
    bool clustering = kHierarchicalDefaults.clustering;
    bool finalGather = kHierarchicalDefaults.finalGather;
    int finalGatherRays = kHierarchicalDefaults.finalGatherRays;
    std::string hierarchySolver{toString(kHierarchicalDefaults.solver)};
    bool solveBounds = kHierarchicalDefaults.alwaysSolveBounds;
    std::uint64_t seed = kHierarchicalDefaults.seed;

    // hierarchical-dm
    double dmMeshSize = kDMDefaults.displayMesh.refineSize;
    int gatherRays = kDMDefaults.gatherRays;
    int indirectRays = kDMDefaults.indirectRays;
    bool dmSplit = kDMDefaults.splitElements;
    int dmMaxEmitters = kDMDefaults.discontinuities.maxEmitters;
    double dmMinOccluderEdge = kDMDefaults.discontinuities.minOccluderEdge;
    int dmMaxSegmentsPerPatch = kDMDefaults.discontinuities.maxSegmentsPerPatch;

    int threads = 0;                  ///< copied from --threads
    std::uint64_t snapshotEvery = 0;  ///< copied from --pvd-every

    /// The option list: v(member, FieldSpec) for every field above but the
    /// two copied from the run options.
    template <class V>
    void fields(V&& v);
};

/// Declare the method options on a subcommand (groups "Method", "Mesh", ...).
void addMethodOptions(CLI::App& app, MethodOptions& o);

/// Options shared by every subcommand that runs a method.
struct RunOptions {
    int threads = 0;     ///< 0: all cores
    bool quiet = false;  ///< -q,--quiet (a short name: declared by addRunOptions)

    template <class V>
    void fields(V&& v);
};
void addRunOptions(CLI::App& app, RunOptions& o);

// A FieldSpec names only what differs from its defaults (designated
// initialisers), which -Wmissing-field-initializers would flag on every line.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"

template <class V>
void MethodOptions::fields(V&& v) {
    v(method, {.name = "method",
               .group = "Method",
               .doc = "Radiosity method: uniform (stored form-factor matrix and a gathering "
                      "solver), progressive (shooting, Cohen et al. 1988), adaptive "
                      "(substructuring, Cohen et al. 1986), hierarchical (Hanrahan et al. 1991 "
                      "with the error bounds of Lischinski et al. 1994), hierarchical-dm (the "
                      "hierarchy on a discontinuity mesh with a final gather, Lischinski et al. "
                      "1993)",
               .choices = methodNames()});

    const std::string mesh = "Mesh (uniform, progressive; the coarse mesh of adaptive)";
    v(elementsPerPatch,
      nonNegative({.name = "elements-per-patch",
                   .group = mesh,
                   .doc = "Target elements per patch when no edge length is given; 0 = the "
                          "method's default (16; 4 for the adaptive coarse mesh)"}));
    v(maxEdge, nonNegative({.name = "max-edge",
                            .group = mesh,
                            .doc = "Largest element edge; overrides --max-edge-relative; "
                                   "0 = unset",
                            .unit = "scene units"}));
    v(maxEdgeRelative,
      nonNegative({.name = "max-edge-relative",
                   .group = mesh,
                   .doc = "Largest element edge as a fraction of the scene diameter; 0 = unset",
                   .unit = "scene diameter"}));

    const std::string ff = "Form factors";
    v(formFactor, {.name = "form-factor",
                   .group = ff,
                   .doc = "Form-factor method of the uniform matrix: quadrature (Lambert's "
                          "formula by Gauss quadrature, times a shadow-ray visible fraction) or "
                          "hemicube (Cohen and Greenberg 1985)",
                   .choices = {"quadrature", "hemicube"}});
    v(quadratureOrder,
      within({.name = "quadrature-order",
              .group = ff,
              .doc = "Gauss points per axis on the receiver (uniform, progressive, adaptive)"},
             1, 16));
    v(shadowRays, within({.name = "shadow-rays",
                          .group = ff,
                          .doc = "Stratified shadow rays per element pair; 0 ignores occlusion"},
                         0, 1 << 20));
    v(hemicubeResolution,
      within({.name = "hemicube-resolution",
              .group = ff,
              .doc = "Pixels along the hemicube's top face (--form-factor hemicube)"},
             2, 8192));
    v(memoryLimitGiB,
      positive({.name = "max-memory",
                .group = ff,
                .doc = "Refuse, before computing, form-factor storage above this size",
                .unit = "GiB"}));

    const std::string sv = "Solver";
    v(solver, {.name = "solver",
               .group = sv,
               .doc = "Solver of the uniform method: direct (dense LU), jacobi, gauss-seidel, "
                      "southwell (Cohen and Wallace 1993, ch. 5)",
               .choices = {"direct", "jacobi", "gauss-seidel", "southwell"}});
    v(tolerance,
      nonNegative({.name = "tolerance",
                   .group = sv,
                   .doc = "Convergence tolerance; 0 = the method's default: relative residual "
                          "1e-6 (uniform, adaptive), unshot power fraction 1e-3 (progressive)"}));
    v(maxIterations, positive({.name = "max-iterations",
                               .group = sv,
                               .doc = "Most solver sweeps (uniform; adaptive: per pass)"}));
    v(directLimit, positive({.name = "direct-limit",
                             .group = sv,
                             .doc = "Largest element count the direct solver accepts"}));

    const std::string pr = "Progressive";
    v(maxShots,
      positive({.name = "max-shots", .group = pr, .doc = "Most shots of progressive refinement"}));
    v(ambient, {.name = "ambient",
                .group = pr,
                .doc = "Add the ambient term (Cohen et al. 1988) to the displayed radiosity"});

    const std::string ad = "Adaptive";
    v(initialLevels,
      within({.name = "initial-levels",
              .group = ad,
              .doc = "Quadtree levels below every coarse patch before the first solve"},
             0, 12));
    v(maxLevels,
      within(
          {.name = "max-levels", .group = ad, .doc = "Deepest quadtree level below a coarse patch"},
          0, 16));
    v(threshold, positive({.name = "threshold",
                           .group = ad,
                           .doc = "Split an element whose luminance differs from a neighbour's "
                                  "by more than this fraction of the mean luminance"}));
    v(minEdgeRelative,
      nonNegative({.name = "min-edge-relative",
                   .group = ad,
                   .doc = "Do not split elements whose longest edge is below this fraction of "
                          "the scene diameter",
                   .unit = "scene diameter"}));
    v(maxElements,
      positive(
          {.name = "max-elements", .group = ad, .doc = "Element budget of the adaptive method"}));
    v(maxPasses, nonNegative({.name = "max-passes",
                              .group = ad,
                              .doc = fmt::format("Most solve-subdivide (adaptive) or refine-solve "
                                                 "(hierarchical) passes; 0 = the method's default "
                                                 "(adaptive 8, hierarchical {})",
                                                 kHierarchicalDefaults.maxPasses)}));

    const std::string hi = "Hierarchical (Hanrahan, Salzman, Aupperle 1991)";
    v(oracle, {.name = "oracle",
               .group = hi,
               .doc = "Link refinement oracle: f (form factor), bf (transported power), bounds "
                      "(error bounds, Lischinski et al. 1994)",
               .choices = oracleNames(),
               .ignoreCase = true});
    v(boundVariant, {.name = "bound-variant",
                     .group = hi,
                     .doc = "Form-factor range of a link for the bounds oracle: estimated "
                            "(tight) or conservative (provable)",
                     .choices = {"estimated", "conservative"}});
    v(fEpsilon,
      positive({.name = "f-epsilon", .group = hi, .doc = "F oracle threshold on the form factor"}));
    v(bfEpsilon, positive({.name = "bf-epsilon",
                           .group = hi,
                           .doc = "BF oracle threshold",
                           .unit = "emitted power"}));
    v(boundsEpsilon, positive({.name = "bounds-epsilon",
                               .group = hi,
                               .doc = "Bounds oracle threshold",
                               .unit = "emitted power"}));
    v(oracleUpperBound,
      {.name = "oracle-upper-bound",
       .group = hi,
       .doc = "Weigh the bounds oracle's kernel range by the source's radiosity upper bound, as "
              "Lischinski et al. 1994 do, instead of its radiosity (refines more; costs a bounds "
              "solve per pass)"});
    v(minAreaRelative, nonNegative({.name = "min-area-relative",
                                    .group = hi,
                                    .doc = "Smallest element that may be split",
                                    .unit = "squared scene diameter"}));
    v(shaftCulling, {.name = "shaft-culling",
                     .group = hi,
                     .doc = "Cast no shadow rays for links whose shaft no patch enters (Haines "
                            "and Wallace 1994)"});
    v(quadratureDepth,
      within({.name = "quadrature-depth",
              .group = hi,
              .doc = "Most levels of adaptive receiver splitting in a link's form-factor "
                     "quadrature"},
             0, 20));
    v(quadratureTolerance,
      positive({.name = "quadrature-tolerance",
                .group = hi,
                .doc = "Relative tolerance of a link's adaptive form-factor quadrature"}));
    v(linearPush, {.name = "linear-push",
                   .group = hi,
                   .doc = "Push irradiance down the hierarchy as a linear function (gradient of "
                          "each fully visible link's form factor), not a constant"});
    v(finalGather, {.name = "final-gather",
                    .group = hi,
                    .doc = "Leaf radiosity of mesh.vtp from a final gather at each leaf's "
                           "centroid (two passes of exact point factors over the leaf's and its "
                           "ancestors' links)"});
    v(finalGatherRays, positive({.name = "final-gather-rays",
                                 .group = hi,
                                 .doc = "Shadow rays per partially visible link in that final "
                                        "gather"}));
    v(clustering, {.name = "clustering",
                   .group = hi,
                   .doc = "Cluster the patches (Smits et al. 1994, Sillion 1995): one initial "
                          "link between the root clusters instead of one per pair of facing "
                          "patches; with the f or bf oracle, no final gather"});
    v(maxInitialLinks,
      positive({.name = "max-initial-links",
                .group = hi,
                .doc = "Refuse scenes with more candidate initial links (pairs of facing "
                       "patches): the initial linking is quadratic in the patch count"}));
    v(maxLinks,
      positive(
          {.name = "max-links", .group = hi, .doc = "Stop with an error above this many links"}));
    v(hierarchySolver, {.name = "hierarchy-solver",
                        .group = hi,
                        .doc = "Iteration between refinement passes: jacobi or gauss-seidel",
                        .choices = {"jacobi", "gauss-seidel"}});
    v(solveBounds, {.name = "solve-bounds",
                    .group = hi,
                    .doc = "Also solve for radiosity bounds with the f and bf oracles (always "
                           "with bounds)"});
    v(seed, {.name = "seed", .group = hi, .doc = "Seed of the hierarchical shadow-ray sampling"});

    const std::string dm = "Discontinuity meshing (hierarchical-dm)";
    v(dmMeshSize,
      nonNegative({.name = "dm-mesh-size",
                   .group = dm,
                   .doc = "Longest display-mesh edge after Delaunay refinement; 0 = only the "
                          "constrained triangulation of the segments",
                   .unit = "scene diameter"}));
    v(gatherRays, positive({.name = "gather-rays",
                            .group = dm,
                            .doc = "Shadow rays per emitter at every display-mesh vertex in the "
                                   "final gather"}));
    v(indirectRays,
      positive({.name = "indirect-rays",
                .group = dm,
                .doc = "Shadow rays from a display-mesh vertex to the source of each partially "
                       "visible link in the final gather of indirect light"}));
    v(dmSplit, {.name = "dm-split",
                .group = dm,
                .doc = "Split the element trees along the discontinuities (false: final gather "
                       "on the display mesh only)"});
    v(dmMaxEmitters,
      nonNegative({.name = "dm-max-emitters",
                   .group = dm,
                   .doc = "Compute wedges for the k most powerful emitters only; 0 = all"}));
    v(dmMinOccluderEdge, nonNegative({.name = "dm-min-occluder-edge",
                                      .group = dm,
                                      .doc = "Occluder edges shorter than this cast no wedges",
                                      .unit = "scene diameter"}));
    v(dmMaxSegmentsPerPatch,
      nonNegative({.name = "dm-max-segments-per-patch",
                   .group = dm,
                   .doc = "Keep at most this many D1/D2 segments per patch, the most "
                          "significant first; 0 = no limit"}));
}

template <class V>
void RunOptions::fields(V&& v) {
    v(threads, nonNegative({.name = "threads",
                            .group = "Run",
                            .doc = "Worker threads; 0 = all cores (at most 4x the cores)"}));
}

#pragma GCC diagnostic pop

}  // namespace hrad::cli
