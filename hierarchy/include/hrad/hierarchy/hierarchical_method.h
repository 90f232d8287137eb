// Hierarchical radiosity as the CLI calls it (`hrad solve --method
// hierarchical`): Hanrahan, Salzman and Aupperle 1991 with the refinement
// oracles F (Hanrahan and Salzman 1990), BF (Hanrahan et al. 1991) and error
// bounds (Lischinski, Smits and Greenberg 1994).
#pragma once

#include <hrad/core/progress.h>
#include <hrad/core/scene.h>
#include <hrad/core/solution.h>
#include <hrad/core/vtk_io.h>

#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace hrad {

class Visibility;

/// What decides that a link is accurate enough (Hanrahan et al. 1991, sec. 3;
/// Lischinski et al. 1994, sec. 4).
enum class Oracle {
    /// Refine while F_rs or F_sr, estimated at the receiver's centroid by
    /// Lambert's formula, exceeds fEpsilon. Geometry only: one pass.
    F,
    /// Refine while max_c B_s,c * F_rs * A_r (the power the link carries)
    /// exceeds bfEpsilon times the emitted power; re-run after every solve.
    BF,
    /// Refine while max_c rho_r,c A_r ((F_hi - F_lo) B_s,c + F (B_s,c^max -
    /// B_s,c^min)) exceeds boundsEpsilon times the emitted power: [F_lo, F_hi]
    /// is the range of the point-to-element form factor over the receiver
    /// (see BoundVariant), the second term the error of gathering the
    /// source's average where its radiosity varies (B^max, B^min over its
    /// leaves). With oracleUsesUpperBound, B_s^hi replaces B_s (Lischinski et
    /// al. 1994). Radiosity bounds B_lo <= B <= B_hi are solved for too.
    Bounds,
};

/// How [F_lo, F_hi] of a link is obtained for the bounds oracle.
enum class BoundVariant {
    /// Lambert's exact unoccluded value at the receiver's corners, centroid
    /// and (with the quadrature value) average; visibility from shadow rays:
    /// full keeps the range, partial sets F_lo = 0, none drops the link.
    /// Tight, but an estimate: the true range can exceed it slightly.
    Estimated,
    /// From the minimum and maximum distance between the elements and the
    /// extreme heights of each above the other's plane, so that the true
    /// kernel provably lies inside; F_lo = 0 unless a shaft test (Haines and
    /// Wallace 1994) finds no blocker between the elements. Loose: F_hi = 1
    /// for touching elements, and with F_lo = 0 wherever a shaft is not empty
    /// the budget sum F <= 1 of the bounds solve goes to the light, so B_hi
    /// is many times B (about 20 times, area-weighted, in the Cornell box).
    /// The oracle weighs by B by default and refines about twice as much as
    /// with the estimated variant; with oracleUsesUpperBound it refines
    /// about twenty times more.
    Conservative,
};

/// Iteration over the hierarchy between refinement passes.
enum class HierarchySolver {
    Jacobi,       ///< gather all links, then push-pull every patch
    GaussSeidel,  ///< gather and push-pull patch by patch, in patch order
};

std::string_view toString(Oracle o);
std::string_view toString(BoundVariant v);
std::string_view toString(HierarchySolver s);
/// "f", "bf" or "bounds" (case-insensitive); throws Error naming the choices.
Oracle parseOracle(std::string_view name);
/// The names parseOracle accepts, in registration order.
std::vector<std::string> oracleNames();
/// "estimated" or "conservative"; throws Error naming the choices.
BoundVariant parseBoundVariant(std::string_view name);
/// "jacobi" or "gauss-seidel"; throws Error naming the choices.
HierarchySolver parseHierarchySolver(std::string_view name);

struct HierarchicalOptions {
    /// Refinement oracle. Default: bounds.
    Oracle oracle = Oracle::Bounds;
    /// Bound variant of the bounds oracle (and of the radiosity bounds it
    /// solves for). Default: estimated.
    BoundVariant bounds = BoundVariant::Estimated;
    /// F oracle threshold on the (dimensionless) form factor. Default 0.02.
    double fEpsilon = 0.02;
    /// BF oracle threshold, as a fraction of the scene's emitted power (the
    /// largest channel). Default 2e-5.
    double bfEpsilon = 2e-5;
    /// Bounds oracle threshold, as a fraction of the scene's emitted power
    /// (the largest channel). Default 2e-5.
    double boundsEpsilon = 2e-5;
    /// Weigh the bounds oracle's kernel range by the source's upper bound
    /// B_s^hi, as Lischinski et al. do, instead of its current radiosity B_s.
    /// The upper bounds of the first passes come from coarse links and are
    /// loose (about twice B in the Cornell box), and links never coarsen, so
    /// this refines two to three times more links for the same accuracy; it
    /// also costs a bounds solve per pass. Default off.
    bool oracleUsesUpperBound = false;
    /// Smallest element that may still be split, as a fraction of the square
    /// of the scene diameter (A_eps of Hanrahan et al.). Default 2e-6 (about
    /// 1.4 mm squares in the 960 mm Cornell box).
    double minAreaRelative = 2e-6;
    /// Stratified, jittered shadow rays per link, paired between the two
    /// elements. Default 16.
    int shadowRays = 16;
    /// Skip the shadow rays of a link whose shaft (the convex hull of its two
    /// elements) no other patch enters: visibility is then provably full.
    /// Default on.
    bool shaftCulling = true;
    /// Most levels of adaptive splitting of the receiver in the quadrature of
    /// a link's form factor (see element_form_factor.h). Default 6.
    int quadratureDepth = 6;
    /// Relative tolerance of that adaptive quadrature. Default 1e-4.
    double quadratureTolerance = 1e-4;
    /// Refuse scenes with more candidate initial interactions (unordered
    /// pairs of patches that face each other; each becomes a link both ways)
    /// than this: the initial linking is quadratic in the patch count.
    /// Default 4,000,000.
    std::size_t maxInitialLinks = 4'000'000;
    /// Cluster the patches (Smits, Arvo and Greenberg 1994; Sillion 1995): a
    /// bounding-volume hierarchy of clusters over the patches (binned SAH)
    /// and one initial link, the root cluster with itself, instead of a link
    /// between every pair of facing patches, so that the initial linking is
    /// no longer quadratic in the patch count (maxInitialLinks does not
    /// apply). Links join clusters and elements in any combination and are
    /// refined by opening the larger end. A cluster transfers isotropically:
    /// it shows a fixed fraction of its members' area in every direction
    /// (1/4 of a one-sided member, 1/2 of a two-sided one), its radiosity is
    /// its members' area-weighted mean, and what it receives over a link is
    /// handed to its members in proportion to their projected area toward
    /// the source (power is kept per link). Visibility between clusters from
    /// shadow rays between points sampled on their members. Not with the
    /// bounds oracle or alwaysSolveBounds (the cluster transfer has no
    /// conservative range), and without the final gather. Default off.
    bool clustering = false;
    /// Stop with an Error once refinement would hold more links than this.
    /// Default 100,000,000 (a few GB).
    std::size_t maxLinks = 100'000'000;
    /// Push irradiance down the hierarchy as a linear function instead of a
    /// constant: each fully visible link also keeps the gradient of its form
    /// factor over the receiver (least squares through the corner samples),
    /// so a sub-element gathers its own share rather than its ancestor's
    /// average. Leaves next to creases, which gather much of their light at
    /// coarser levels, then come out right; power is unchanged, as the linear
    /// part averages to zero over the receiver. Default on.
    bool linearPush = true;
    /// Most refine-solve passes (Hanrahan et al. 1991, fig. 6). Default 12.
    int maxPasses = 12;
    /// Iteration between passes. Default Gauss-Seidel.
    HierarchySolver solver = HierarchySolver::GaussSeidel;
    /// Stop iterating when the change of one sweep, as unbalanced power
    /// sum_leaves A sum_c |dB| over the emitted power, falls below this.
    /// Default 1e-6.
    double solveTolerance = 1e-6;
    /// Most sweeps per solve. Default 1000.
    int maxIterations = 1000;
    /// Also solve for radiosity bounds B_lo <= B <= B_hi when the oracle is
    /// not `bounds` (they then come from the estimated or conservative link
    /// ranges of the chosen variant, computed for every link). Default off.
    bool alwaysSolveBounds = false;
    /// Output each leaf's radiosity from a final gather at its centroid
    /// (HierarchicalSolver::gatherAt: exact point-to-element factors over the
    /// links of the leaf and its ancestors) instead of the value pushed down
    /// to it, in two passes, the second gathering from the first's values. A
    /// leaf that gathers at coarse levels, next to a crease, gets what its
    /// own position sees (furnace crease leaves: 11% -> 0.6% with the bounds
    /// oracle); the solve, its energy balance, the bounds and the vertex
    /// values are unchanged. Default on.
    bool finalGather = true;
    /// Shadow rays from a leaf's centroid to the source of each partially
    /// visible link in the final gather. Default 4.
    int finalGatherRays = 4;
    /// Worker threads for refinement and gathering; 0 = all cores. Results
    /// are identical for any value. Default 0.
    int threads = 0;
    /// Seed of the shadow-ray sampling. Default 1.
    std::uint64_t seed = 1;
    /// Progress of the refinement passes (interactions evaluated) and the
    /// final gathers (points); not part of the results. Default none.
    ProgressCallback progress;

    nlohmann::json toJson() const;
};

/// Called after every refine-solve pass with the leaf solution of that pass
/// (for a .pvd series) and the pass number (0 = first).
using HierarchicalPassCallback = std::function<void(const MeshSolution& solution, int pass)>;

struct HierarchicalResult {
    /// Leaf elements (crack-free: vertices welded within smoothing groups,
    /// i.e. coplanar patches of one material, so vertex radiosity is not
    /// averaged across creases or a light's edge; T-vertices inserted as
    /// extra collinear corners) with radiosity, vertex radiosity, extra cell data
    /// `links_gathered` (links at the leaf or an ancestor) and, when bounds
    /// were solved, `radiosity_lower` and `radiosity_upper`; stats per the
    /// issue (see HierarchicalSolver::stats()).
    MeshSolution solution;
    /// links.vtp: one line per link from receiver centroid to source centroid,
    /// cell data form_factor, transport (B_s F, RGB), receiver_level,
    /// source_level, visibility (0 none, 1 partial, 2 full), receiver_cluster
    /// and source_cluster (1 where that end is a cluster; its level is then
    /// the cluster's depth in the cluster hierarchy).
    PolyData links;
    /// clusters.vtp with clustering (HierarchicalSolver::clustersPolyData),
    /// else empty.
    PolyData clusters;
};

/// The refine-solve loop to convergence (no link refined in a pass, solve
/// below tolerance) or options.maxPasses. Throws Error on a refused scene
/// (too many initial links or links).
MeshSolution solveHierarchical(const Scene& scene, const Visibility& vis,
                               const HierarchicalOptions& options = {},
                               const HierarchicalPassCallback& onPass = {});
/// The same, also returning the links as PolyData for links.vtp.
HierarchicalResult solveHierarchicalWithLinks(const Scene& scene, const Visibility& vis,
                                              const HierarchicalOptions& options = {},
                                              const HierarchicalPassCallback& onPass = {});

}  // namespace hrad
