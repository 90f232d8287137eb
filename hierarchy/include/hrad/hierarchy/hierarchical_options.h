// The options of hierarchical radiosity (Hanrahan, Salzman and Aupperle
// 1991): the refinement oracles F (Hanrahan and Salzman 1990), BF (Hanrahan
// et al. 1991) and error bounds (Lischinski, Smits and Greenberg 1994), the
// bound variants, the iteration, and the declaration of the options that the
// command line, scene files and stats.json take from them (fields()). The
// one-shot entry point is hierarchical_method.h; the step-by-step solver is
// hierarchical_solver.h.
#pragma once

#include <hrad/core/option_fields.h>
#include <hrad/core/progress.h>
#include <hrad/core/solution.h>
#include <hrad/hierarchy/polynomial_basis.h>

#include <nlohmann/json.hpp>

#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace hrad::hierarchy {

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
    /// For a Galerkin basis (HierarchicalOptions::basis not constant):
    /// refine while max_c rho_r,c A_r (E_0 |B_s,c| + max_j>0 E_j
    /// sum_j>0 |b_s,j,c|) exceeds
    /// coefficientEpsilon times the emitted power, where E_j is the RMS over
    /// the receiver of the difference between the irradiance the link's
    /// coupling block delivers from the source's basis function j and a
    /// higher-order estimate of it (one more Gauss point per direction on
    /// the receiver, visibility per point and source cell), and b_s,j the
    /// source's coefficients (b_s,0 = B_s).
    /// The change covers both the block's quadrature error and the part of
    /// the irradiance the receiver's degree-k basis cannot hold (after
    /// RenderPark's Galerkin radiosity, Bekaert and Willems 1996, "Error
    /// Control for Radiosity", Eurographics Rendering Workshop; with the
    /// receiver's corners, coefficientCornerWeight). Links to
    /// or from a cluster, which couple by F alone, refine while the power
    /// they carry, max_c B_s,c F A_r, exceeds the same threshold.
    Coefficient,
};

/// How [F_lo, F_hi] of a link is obtained for the bounds oracle.
/// How a cluster shows its members' area toward a link (cluster_links.h).
enum class ClusterKind {
    /// Sillion 1995: the mean over all directions, 1/4 of a one-sided
    /// member's area and 1/2 of a two-sided one's, whatever the direction.
    Isotropic,
    /// The members' projected area toward the other end, sum A_m cos+_m,
    /// as Smits, Arvo and Greenberg 1994 sum their members: exact for
    /// coplanar members seen from afar, and in every direction below the
    /// kernel bound summed member by member that the radiosity bounds use.
    Oriented,
};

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
std::string_view toString(ClusterKind k);
std::string_view toString(HierarchySolver s);
/// "f", "bf" or "bounds" (case-insensitive); throws Error naming the choices.
Oracle parseOracle(std::string_view name);
/// The names parseOracle accepts, in registration order.
std::vector<std::string> oracleNames();
/// "estimated" or "conservative"; throws Error naming the choices.
BoundVariant parseBoundVariant(std::string_view name);
/// "isotropic" or "oriented"; throws Error naming the choices.
ClusterKind parseClusterKind(std::string_view name);
/// "jacobi" or "gauss-seidel"; throws Error naming the choices.
HierarchySolver parseHierarchySolver(std::string_view name);
/// The parsers as option fields read them (core/option_fields.h).
inline void fromString(std::string_view s, Oracle& o) {
    o = parseOracle(s);
}
inline void fromString(std::string_view s, BoundVariant& v) {
    v = parseBoundVariant(s);
}
inline void fromString(std::string_view s, ClusterKind& k) {
    k = parseClusterKind(s);
}
inline void fromString(std::string_view s, HierarchySolver& h) {
    h = parseHierarchySolver(s);
}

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
    /// Coefficient oracle threshold, as a fraction of the scene's emitted
    /// power (the largest channel). Default 2e-5.
    double coefficientEpsilon = 2e-5;
    /// Weight of the receiver's corners in the coefficient oracle's E_j:
    /// E_j^2 = (RMS over the receiver's finer Gauss rule)^2 + w * (mean over
    /// its corners, pulled 1% toward the centroid, of the squared residual).
    /// Gauss points stay clear of an element's boundary, so a kernel that is
    /// singular along it (a contact, a room corner) goes unseen while the
    /// polynomial overshoots there, and vertex values are read there. 0 =
    /// Gauss points alone.
    double coefficientCornerWeight = 1.0;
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
    /// a link's form factor (see element_form_factor.h). An accepted link
    /// whose estimate is still above its tolerance there (a contact) is
    /// integrated deeper, up to 12 levels, and then refined if it may split.
    /// Default 6.
    int quadratureDepth = 6;
    /// Relative tolerance of that adaptive quadrature's estimated error.
    /// Default 1e-3: the estimate holds on sampled links of the Cornell box
    /// and the furnished room, whose mean error is then 2e-5 to 5e-5 of F
    /// (test_quadrature_error.cpp).
    double quadratureTolerance = 1e-3;
    /// Bound on the relative error of the far-field form of Lambert's
    /// factor (far_field.h: the point-source factor of a small distant
    /// source with its second-order correction) wherever it stands in for
    /// Lambert's formula: in the display gather's link factors, and in the
    /// link quadrature, where it is also at most a tenth of
    /// quadratureTolerance (and counts in the link's error estimate). Each
    /// evaluation takes it only where its rigorous bound is within this;
    /// 0 turns it off. Default 0 (off): at 1e-4 it left the errors of the
    /// Cornell box and the furnished room unchanged to four digits, but
    /// room-boxes-500 took about 14% more CPU and the Cornell link
    /// quadrature 9% more (preparing the sources costs more than the
    /// cheaper evaluations save); 1e-4 is the value it was measured at.
    double farFieldTolerance = 0.0;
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
    /// shadow rays between points sampled on their members. For the
    /// error-bounds oracle and the radiosity bounds a cluster link has the
    /// conservative range 0 to the kernel's bound summed member by member
    /// (cluster_links.h). Without the leaf final gather (finalGather); the
    /// final gather of hierarchical-dm covers cluster links. Default off;
    /// on by itself from clusterAbovePatches patches.
    bool clustering = false;
    /// Cluster without being asked (as if clustering were on) from this
    /// many patches; 0 = only when clustering is on. Below it the initial
    /// links between facing patches are cheap and exact; from a few
    /// thousand patches they are the refinement's largest cost and soon
    /// above maxInitialLinks (room-boxes-K passes 4,000,000 candidates near
    /// 3,000 patches). Default 2,000.
    std::size_t clusterAbovePatches = 2000;
    /// How a cluster transfers (ClusterKind): isotropic (Sillion 1995), or
    /// oriented by its members' projected area toward the link. Default
    /// isotropic.
    ClusterKind clusterKind = ClusterKind::Isotropic;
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
    /// Polynomial degree of radiosity on every element (Galerkin radiosity,
    /// Zatz 1993; in the hierarchy, Gortler, Schroder, Cohen and Hanrahan
    /// 1993): constant (the mean alone, with linearPush's irradiance
    /// gradient), or an orthonormal basis of degree 1 to 3 (Legendre products
    /// on quads, an orthonormal basis of P_k on triangles and other convex
    /// polygons; polynomial_basis.h)
    /// with coupling blocks by quadrature and exact two-scale push-pull
    /// (bases/galerkin_basis.h); linearPush then does not apply. The f, bf and
    /// bounds oracles judge a link by its mean coupling F; the coefficient
    /// oracle by its whole block. Default constant.
    ElementBasis basis = ElementBasis::Constant;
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
    /// Split the element trees along the supporting lines of the scene's
    /// contact and intersection segments (D0: where a block stands on the
    /// floor; discontinuity.h's computeContacts) before the first
    /// refinement, the 2D BSP of ElementTree::splitAlongSegments (Baum,
    /// Rushmeier and Winget 1989; Lischinski, Tampieri and Greenberg 1992).
    /// No floor element then reaches under a block, and as each line cuts
    /// the whole element it crosses (the first the whole floor), the floor
    /// elements before a block's face mostly end at the face's plane. An
    /// element that mixes floor a face sees with floor it cannot (under the
    /// block, beside it in its shadow) makes the face gather the mixed mean:
    /// on the Cornell box the block sides come out 1.5-3.5% too dark and the
    /// vertex values -0.62% overall; -0.12% with the split (-0.5% when only
    /// the elements along each segment, subdivided small first, are cut),
    /// and within 0.13% for every basis: issue 12's dark bias.
    /// The leaves the split leaves wholly under a solid (the floor under a
    /// box open at the bottom) are hidden: no links, black, and left out of
    /// the vertex values (HierarchyState::hidden). hierarchical-dm splits
    /// along every discontinuity itself (--dm-split) and ignores this.
    /// Default on. Off is regular subdivision (figures 5 and 6 compare it
    /// with hierarchical-dm). What the split leaves: coarse partly visible
    /// light links at floor elements beside a face, whose mean the face's
    /// bottom gathers (room4's vertex L2 is no better with the split, its
    /// mean signed error is).
    bool contactSplit = true;
    /// Worker threads for refinement and gathering; 0 = all cores. Results
    /// are identical for any value. Default 0.
    int threads = 0;
    /// Seed of the shadow-ray sampling. Default 1.
    std::uint64_t seed = 1;
    /// Progress of the refinement passes (interactions evaluated) and the
    /// final gathers (points); not part of the results. Default none.
    ProgressCallback progress;
    /// Also build the coarser cuts of the trees (HierarchicalResult::
    /// coarserHighOrder), the higher-order candidates of `--display auto`
    /// besides mesh_ho.vtu's leaves. Set by the caller that chooses the
    /// display, not an option of the solve; nothing else reads it. Default
    /// off.
    bool coarserCuts = false;

    /// The fields under their option names (its fieldsJson).
    nlohmann::json toJson() const;

    /// The options of the hierarchy alone, each declared once (name, range,
    /// meaning; the default is the member's initial value) for the command
    /// line, scene files, stats.json and the README
    /// (core/option_fields.h). Shadow rays, passes, tolerance, iterations and
    /// threads are shared with other methods under one name and declared by
    /// the caller (FieldSpec::shared).
    template <class V>
    void fields(V&& v);
};

// A FieldSpec names only what differs from its defaults (designated
// initialisers), which -Wmissing-field-initializers would flag on every line.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"

template <class V>
void HierarchicalOptions::fields(V&& v) {
    const std::string hi = "Hierarchical (Hanrahan, Salzman, Aupperle 1991)";
    v(oracle, {.name = "oracle",
               .group = hi,
               .doc = "Link refinement oracle: f (form factor), bf (transported power), bounds "
                      "(error bounds, Lischinski et al. 1994), coefficient (a Galerkin basis's "
                      "coupling against a higher-order estimate; needs --basis linear, "
                      "quadratic or cubic)",
               .choices = oracleNames(),
               .ignoreCase = true});
    v(bounds, {.name = "bound-variant",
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
    v(coefficientEpsilon,
      positive({.name = "coefficient-epsilon",
                .group = hi,
                .doc = "Coefficient oracle threshold (a link's coupling against a higher-order "
                       "estimate, weighted by the source's coefficients)",
                .unit = "emitted power"}));
    v(coefficientCornerWeight,
      nonNegative({.name = "coefficient-corner-weight",
                   .group = hi,
                   .doc = "Weight of the receiver's corners beside its Gauss points in the "
                          "coefficient oracle's residual (0 = Gauss points alone)"}));
    v(oracleUsesUpperBound,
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
                     "quadrature; a link still above its tolerance there is integrated deeper "
                     "(up to 12 levels), then refined where the error left matters at the "
                     "oracle's tolerance"},
             0, 20));
    v(quadratureTolerance,
      positive({.name = "quadrature-tolerance",
                .group = hi,
                .doc = "Relative tolerance of the estimated error of a link's adaptive form-factor quadrature"}));
    v(farFieldTolerance,
      within({.name = "far-field-tolerance",
              .group = hi,
              .doc = "Bound on the relative error of the far-field form of Lambert's factor "
                     "(a small distant source as a point source with its second-order "
                     "correction), taken per evaluation where its bound is within this: in "
                     "the display gather and, within a tenth of --quadrature-tolerance, in "
                     "link quadrature; 0 turns it off"},
             0.0, 0.1));
    v(linearPush, {.name = "linear-push",
                   .group = hi,
                   .doc = "Push irradiance down the hierarchy as a linear function (gradient of "
                          "each fully visible link's form factor), not a constant"});
    v(basis, {.name = "basis",
              .group = hi,
              .doc = "Radiosity basis on every element: constant, or the orthonormal polynomials "
                     "of degree 1-3 of Galerkin radiosity (Zatz 1993): linear, quadratic, cubic",
              .choices = {"constant", "linear", "quadratic", "cubic"}});
    v(finalGather, {.name = "final-gather",
                    .group = hi,
                    .doc = "Leaf radiosity of mesh.vtp from a final gather at each leaf's "
                           "centroid (two passes of exact point factors over the leaf's and its "
                           "ancestors' links)"});
    v(contactSplit, {.name = "contact-split",
                     .group = hi,
                     .doc = "Split the element trees along the lines of contact and intersection "
                            "segments (D0) before the first refinement, so no floor element reaches "
                            "under a block or far across the plane of its faces; the leaves wholly "
                            "under a solid neither gather nor shoot (hierarchical; hierarchical-dm "
                            "splits along every discontinuity, --dm-split)"});
    v(finalGatherRays, positive({.name = "final-gather-rays",
                                 .group = hi,
                                 .doc = "Shadow rays per partially visible link in that final "
                                        "gather"}));
    v(clustering, {.name = "clustering",
                   .group = hi,
                   .doc = "Cluster the patches (Smits et al. 1994, Sillion 1995): one initial "
                          "link between the root clusters instead of one per pair of facing "
                          "patches (on by itself from --cluster-above-patches patches)"});
    v(clusterAbovePatches,
      {.name = "cluster-above-patches",
       .group = hi,
       .doc = "Cluster as with --clustering from this many patches (0: only with --clustering)"});
    v(clusterKind, {.name = "cluster-kind",
                    .group = hi,
                    .doc = "How a cluster shows its members toward a link: isotropic (a fixed "
                           "fraction of their area, Sillion 1995) or oriented (their projected "
                           "area toward the link, Smits et al. 1994)",
                    .choices = {"isotropic", "oriented"}});
    v(maxInitialLinks,
      positive({.name = "max-initial-links",
                .group = hi,
                .doc = "Refuse scenes with more candidate initial links (pairs of facing "
                       "patches): the initial linking is quadratic in the patch count"}));
    v(maxLinks,
      positive(
          {.name = "max-links", .group = hi, .doc = "Stop with an error above this many links"}));
    v(solver, {.name = "hierarchy-solver",
               .group = hi,
               .doc = "Iteration between refinement passes: jacobi or gauss-seidel",
               .choices = {"jacobi", "gauss-seidel"}});
    v(alwaysSolveBounds, {.name = "solve-bounds",
                          .group = hi,
                          .doc = "Also solve for radiosity bounds with the f and bf oracles "
                                 "(always with bounds)"});
    v(seed, {.name = "seed", .group = hi, .doc = "Seed of the hierarchical shadow-ray sampling"});
    v(shadowRays, {.name = "shadow-rays", .shared = true});
    v(maxPasses, {.name = "max-passes", .shared = true});
    v(solveTolerance, {.name = "tolerance", .shared = true});
    v(maxIterations, {.name = "max-iterations", .shared = true});
    v(threads, {.name = "threads", .shared = true});
}

#pragma GCC diagnostic pop

/// Called after every refine-solve pass with the leaf solution of that pass
/// (for a .pvd series) and the pass number (0 = first).
using HierarchicalPassCallback = std::function<void(const MeshSolution& solution, int pass)>;

}  // namespace hrad::hierarchy
