// The stateful form of hierarchical radiosity, for repeated refine and solve
// steps, tests and benchmarks; solveHierarchical() is the one-off call.
#pragma once

#include <hrad/core/lagrange_vtu.h>
#include <hrad/core/math.h>
#include <hrad/core/scene.h>
#include <hrad/core/solution.h>
#include <hrad/core/vtk_io.h>
#include <hrad/hierarchy/element_tree.h>
#include <hrad/hierarchy/folded_gather.h>
#include <hrad/hierarchy/hierarchical_options.h>
#include <hrad/hierarchy/links.h>

#include <nlohmann/json.hpp>

#include <array>
#include <memory>
#include <span>
#include <vector>

namespace hrad {
class Visibility;
}  // namespace hrad
namespace hrad::dm {
struct DiscontinuitySet;
}  // namespace hrad::dm

namespace hrad::hierarchy {
struct HierarchyState;

/// What gatherAt visited at its points, by class: the links it read (those
/// received by the point's leaf, by the leaf's ancestors, and by the
/// clusters above its patch), and the sources it summed after opening the
/// near ones into their children: fully visible ones at their exact
/// unoccluded factor, partly visible ones by shadow rays or by their link's
/// visible fraction; of each, those that are clusters, and of all, those
/// that emit. The measure of where a final gather's work goes.
struct GatherCounts {
    std::uint64_t points = 0;
    std::uint64_t linksAtLeaf = 0, linksAtAncestors = 0, linksAtClustersAbove = 0;
    std::uint64_t sourcesFull = 0, sourcesRays = 0, sourcesFraction = 0;
    std::uint64_t clustersFull = 0, clustersRays = 0, clustersFraction = 0;
    std::uint64_t emitterSources = 0;
    /// Links read from their receiver's folded field (FoldedGather) instead
    /// of one by one, and the fields read.
    std::uint64_t linksFolded = 0, fieldsRead = 0;
    GatherCounts& operator+=(const GatherCounts& o) {
        points += o.points;
        linksAtLeaf += o.linksAtLeaf;
        linksAtAncestors += o.linksAtAncestors;
        linksAtClustersAbove += o.linksAtClustersAbove;
        sourcesFull += o.sourcesFull;
        sourcesRays += o.sourcesRays;
        sourcesFraction += o.sourcesFraction;
        clustersFull += o.clustersFull;
        clustersRays += o.clustersRays;
        clustersFraction += o.clustersFraction;
        emitterSources += o.emitterSources;
        linksFolded += o.linksFolded;
        fieldsRead += o.fieldsRead;
        return *this;
    }
};

class HierarchicalSolver {
  public:
    /// Checks the options (throws Error on a bad value); no work yet.
    HierarchicalSolver(const Scene& scene, const Visibility& vis, const HierarchicalOptions& opts);
    ~HierarchicalSolver();
    HierarchicalSolver(const HierarchicalSolver&) = delete;
    HierarchicalSolver& operator=(const HierarchicalSolver&) = delete;

    /// Refine and solve alternately (Hanrahan et al. 1991, sec. 4) until a
    /// pass refines no link, or maxPasses; `onPass` sees every pass's leaves.
    void run(const HierarchicalPassCallback& onPass = {});

    /// Split patch `patch`'s element tree along segments in its frame (a 2D
    /// BSP, ElementTree::splitAlongSegments) before the first refinement, so
    /// that no leaf straddles them (Lischinski, Tampieri and Greenberg 1993).
    /// Splits leaving a child below the minimum element area are skipped.
    /// Returns the number of splits. Throws Error once refinement has begun.
    int splitAlongSegments(int patch, std::span<const std::array<Vec2, 2>> segments);
    /// The same for every patch at once (`perPatch[p]` for patch p; it may
    /// be shorter than the patch count), with one update of the per-element
    /// arrays: the form for scenes of many patches. Returns the splits.
    std::int64_t splitAlongSegments(std::span<const std::vector<std::array<Vec2, 2>>> perPatch);
    /// After splitting along `set`'s segments: mark the leaves of the
    /// patches its D0 segments cut that lie wholly under a solid resting on
    /// the patch (the floor under a box open at the bottom) as hidden, as
    /// HierarchicalOptions::contactSplit does. A hidden leaf neither gathers
    /// nor shoots, and an element holding hidden area is a source of the
    /// radiosity of its exposed part and hands what it gathers to that part
    /// alone (HierarchyState::exposedArea). Throws Error once refinement has
    /// begun.
    void markHidden(const dm::DiscontinuitySet& set);
    /// Per element, the area of its leaves that are not hidden, once
    /// hidden leaves are marked (markHidden, HierarchicalOptions::
    /// contactSplit); else empty.
    std::span<const double> exposedAreas() const;

    /// Final gather over the links at surface point `x` of `patch`
    /// (Lischinski, Tampieri and Greenberg 1993, sec. 5): every link of x's
    /// leaf and of its ancestors contributes Lambert's exact point-to-element
    /// factor from x to its source times the source's radiosity, fully visible
    /// links without rays, partially visible ones with the visible fraction of
    /// `shadowRays` stratified rays from x (seeded by `seed`; rays are added
    /// to `rays`). With `reflectedOnly` sources count only their reflected
    /// radiosity B - E, which leaves the emitters' direct light to the
    /// caller. A source that x sees at a point factor above `descendFactor`
    /// is replaced by its children where the tree has them (their factors
    /// sum to its own), so that nearby sources contribute their resolved
    /// variation rather than their average; a fully visible source adds the
    /// first moments of its radiosity against the kernel's gradient over it
    /// (with the linear push, which keeps them; source_moments.h), so that
    /// a source brighter where x sees it best is not taken at its mean.
    /// Returns the irradiance H
    /// (B = E + rho H) at x. `sourceB`, when given, replaces the solve's
    /// radiosity of every element as the sources' value. Of the partly
    /// visible element sources only the brightest by unoccluded
    /// contribution F B cast rays: at most `maxSampled` (0: no limit), and
    /// those that carry `sampledShare` of their light; the others take
    /// their link's visible fraction (its F over Lambert's factor from the
    /// receiver's centroid). `linkFractions`, when given, holds those
    /// fractions for every link (linkVisibleFractions()), which many
    /// gathers then need not evaluate again; the result is the same.
    /// `maxOpenedClusters` (0: no limit) bounds the clusters that x opens
    /// into their children this way: those of largest point factor first;
    /// the others give their own radiosity at their point factor, as in the
    /// solve. When fewer would open, the gather is the unlimited one.
    /// `counts`, when given, adds what the gather visited (GatherCounts).
    /// `folded`, when given (made by foldedGather() with the same
    /// reflectedOnly, sourceB, linkFractions and descendFactor), stands for
    /// the links it folds at the elements with a field: they are read from
    /// the field, and none of them casts rays.
    Color gatherAt(int patch, Vec3 x, bool reflectedOnly, int shadowRays, std::uint64_t seed,
                   std::uint64_t& rays, double descendFactor = 0.02,
                   std::span<const Color> sourceB = {}, double sampledShare = 1.0,
                   int maxSampled = 0, std::span<const double> linkFractions = {},
                   std::span<const double> linkFactors = {}, int maxOpenedClusters = 0,
                   GatherCounts* counts = nullptr, const FoldedGather* folded = nullptr) const;
    /// The folded fields (folded_gather.h) for gathers with these
    /// parameters of gatherAt; `foldPartial` where the gathers let partly
    /// visible sources take their link's visible fraction (maxSampled > 0
    /// or sampledShare < 1), which the folded ones then take. Built in
    /// parallel, the same for any thread count; valid until the next
    /// refinement or solve, and `sourceB` and `linkFractions` must outlive
    /// it.
    std::unique_ptr<FoldedGather> foldedGather(bool reflectedOnly, std::span<const Color> sourceB,
                                               std::span<const double> linkFractions,
                                               double descendFactor, bool foldPartial,
                                               const GatherFoldOptions& opts) const;
    /// For gathers at many points `xs` of `patch`: per point, Lambert's
    /// factor from it to the source of every link gatherAt visits there, in
    /// its order (the leaf's links, then each ancestor's), NaN where gatherAt
    /// takes another form (cluster and two-sided sources). Point i's row is
    /// [row[i], row[i+1]) of the result, its `linkFactors`. Each source is
    /// evaluated at all the points below its receiver at once (core's SIMD
    /// kernel, whose values do not depend on how many points it is given):
    /// the gather is the same, at a fraction of the cost. Where the source
    /// is small and distant, its far-field form (far_field.h) within
    /// HierarchicalOptions::farFieldTolerance stands in for Lambert's.
    /// With `folded` (gatherAt's), a row leaves out the links that gatherAt
    /// reads from a field, as gatherAt's visit of the links does: neither
    /// looks at them.
    std::vector<double> gatherFactors(int patch, std::span<const Vec3> xs,
                                      std::vector<std::size_t>& row,
                                      const FoldedGather* folded = nullptr) const;
    /// Per link: its visible fraction as gatherAt takes it, F_l over
    /// Lambert's unoccluded factor from the receiver's centroid to the
    /// source, clamped to [0, 1]; -1 where that factor is not positive or
    /// either end is a cluster. Computed in parallel, the same for any
    /// thread count; valid until the next refinement.
    std::vector<double> linkVisibleFractions() const;

    /// One refinement pass over all links with the current solution (the
    /// first call creates the initial links between facing, not fully
    /// occluded patches). Returns the number of links that were split.
    std::size_t refine();
    /// Iterate gather / push-pull to the tolerance (and the bounds solve when
    /// enabled). Returns the sweeps of the radiosity solve.
    int solve();

    const ElementTree& elements() const;
    const LinkSet& links() const;
    /// Per element (every level): radiosity, and its bounds if solved.
    std::span<const Color> radiosity() const;
    std::span<const Color> radiosityLower() const;
    std::span<const Color> radiosityUpper() const;
    bool hasBounds() const;
    /// Radiosity of the leaf of `patch` containing surface point `x`.
    Color radiosityAt(int patch, Vec3 x) const;

    /// Leaf mesh with radiosity and the stats below.
    MeshSolution meshSolution() const;
    /// links.vtp content (see HierarchicalResult::links).
    PolyData linksPolyData() const;
    /// clusters.vtp content (HierarchyState::clustersPolyData); empty
    /// without clustering.
    PolyData clustersPolyData() const;
    /// mesh_ho.vtu content: with a Galerkin basis (HierarchicalOptions::basis)
    /// the leaves as Lagrange cells of its degree with the basis's radiosity
    /// at their nodes; no cells in the constant basis. depth >= 0: the cut
    /// of the trees at that level (HierarchyState::lagrangeMesh).
    LagrangeMesh lagrangeMesh(int depth = -1) const;
    /// A Galerkin basis's directed link `link` (receiver r, source s) against
    /// a finer integration of its coupling: for each basis function j of s,
    /// E_j, the RMS over r of g_j(x) - sum_i K_ij phi_i^r(x), K the block
    /// the link holds (K_00 its F), g_j(x) = int_s k V phi_j^s dA at r's
    /// `receiverRule` x `receiverRule` Gauss points, s cut into
    /// `sourceCells` x `sourceCells` cells (Lambert's factor of each times
    /// phi_j's mean over it; one shadow ray per point and cell on a partly
    /// visible link). At (k+3, k+1) these are the coefficient oracle's E_j
    /// (GalerkinBasis::couplingErrors); at high orders the link's own
    /// coupling error. Also that error weighed by s's current coefficients.
    CouplingResidual couplingResidual(std::uint32_t link, int receiverRule,
                                      int sourceCells) const;
    /// The cuts at depth 0, 1, ... up to the deepest leaf's level - 1: the
    /// coarser higher-order displays for the choice per patch.
    std::vector<LagrangeMesh> coarserLagrangeMeshes() const;
    /// Counts, rays, timings, memory, passes, residual, energy balance,
    /// oracle and parameters.
    nlohmann::json stats() const;

  private:
    std::unique_ptr<HierarchyState> s_;
};

/// Per element of `t`: the values of `leaves` (leafValues[i] of leaves[i]),
/// area-weighted means of their children at the other elements; with
/// `exposedArea` (HierarchicalSolver::exposedAreas, per element) the means
/// weighted by it, over the children's exposed parts.
std::vector<Color> pulledUp(const ElementTree& t, std::span<const int> leaves,
                            std::span<const Color> leafValues,
                            std::span<const double> exposedArea = {});

}  // namespace hrad::hierarchy
