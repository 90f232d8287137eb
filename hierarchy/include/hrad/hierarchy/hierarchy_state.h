// Internal: the state shared by the hierarchy's translation units (element
// trees, links, per-element solution arrays, counters). Not an interface for
// other modules; use HierarchicalSolver.
#pragma once

#include <hrad/core/lagrange_vtu.h>
#include <hrad/core/scene.h>
#include <hrad/core/solution.h>
#include <hrad/core/visibility.h>
#include <hrad/hierarchy/element_tree.h>
#include <hrad/hierarchy/hierarchical_options.h>
#include <hrad/hierarchy/links.h>
#include <hrad/hierarchy/shaft.h>

#include <tbb/task_arena.h>

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace hrad::hierarchy {

/// An interaction between elements p and q, refined as one (Hanrahan et
/// al. 1991 link both ways): p gathers F_pq B_q and q gathers F_qp B_p with
/// A_p F_pq = A_q F_qp, so the pair carries power both ways consistently and
/// the discrete energy balance holds exactly whatever the levels. Evaluated
/// once (form factor, ranges, visibility), then only re-judged.
struct Interaction {
    std::int32_t p = -1, q = -1;
    float F = 0.f;               ///< F_pq; F_qp = F_pq A_p / A_q
    float loP = 0.f, hiP = 0.f;  ///< range of the point factor to q over p
    float loQ = 0.f, hiQ = 0.f;  ///< range of the point factor to p over q
    /// Gradient of the point factor over p (in p's frame) and over q: the
    /// linear push's coupling (bases/linear_push_basis.h). A Galerkin basis
    /// has no use for them, and the coefficient oracle keeps its coupling
    /// errors there instead (oracles/coefficient_oracle.h): E_0 and
    /// max_j>0 E_j of p receiving (gPu, gPv) and of q receiving (gQu, gQv).
    float gPu = 0.f, gPv = 0.f, gQu = 0.f, gQv = 0.f;
    std::uint8_t vis = 0;
    std::uint8_t evaluated = 0;
    /// The shaft of this pair or of an ancestor pair held no other patch:
    /// nor does this pair's, which lies inside it (refinement.cpp).
    std::uint8_t shaftEmpty = 0;
    /// A pair kept from an earlier pass: its directed links received by p
    /// and by q in HierarchyState::links (kNoLink where that side does not
    /// gather), copied when the links are expanded again. Its gradients are
    /// not restored (the links hold their coupling); the coefficient
    /// oracle's errors are (HierarchyState::pairErrors).
    std::uint32_t linkP = kNoLink, linkQ = kNoLink;
    static constexpr std::uint32_t kNoLink = 0xffffffffu;
};

/// An interaction kept between refinement passes, stored once: its F,
/// ranges and coupling are those of its directed links in
/// HierarchyState::links, which it indexes. 20 bytes, 10 per directed link,
/// where a whole Interaction would repeat 48.
struct StoredInteraction {
    std::int32_t p = -1, q = -1;
    /// The link received by p; where p does not gather, the bits of F_pq
    /// (which no link holds exactly: q's link has F_qp in single precision).
    std::uint32_t toP = 0;
    std::uint32_t toQ = 0;  ///< the link received by q, where q gathers
    std::uint8_t vis = 0, shaftEmpty = 0;
};

/// SplitBoth: a cluster's link with itself opens into the links among its
/// children (each unordered pair once, and each child with itself).
enum class LinkDecision : std::uint8_t { Accept, Drop, SplitP, SplitQ, SplitBoth };

struct PassRecord {
    int pass = 0;
    std::size_t linksSplit = 0, links = 0, elements = 0, leaves = 0;
    std::uint64_t rays = 0;
    double refineSeconds = 0.0, solveSeconds = 0.0;
    int iterations = 0, boundsIterations = 0;
    double change = 0.0;
};

struct EnergyReport {
    Color emitted{0.0}, absorbed{0.0}, escaped{0.0};
    double relativeImbalance = 0.0;  ///< max_c |emitted - absorbed - escaped| / emitted
};

/// A leaf's form-factor sum over its own and its ancestors' links (with the
/// linear push, the pushed value at its centroid) and its gain: reflectance
/// times that sum, the largest channel (row_gain.cpp).
struct LeafGain {
    int leaf = -1;
    double formFactorSum = 0.0, gain = 0.0;
};

struct HierarchyState {
    HierarchyState(const Scene& scene, const Visibility& vis, const HierarchicalOptions& opts);

    const Scene& scene;
    const Visibility& vis;
    HierarchicalOptions opts;
    tbb::task_arena& arena;  ///< computeArena(opts.threads)
    ElementTree tree;
    PatchBvh bvh;
    /// The refined interactions (persist between passes) and the directed
    /// links expanded from them, sorted by receiver, that the solve reads.
    std::vector<StoredInteraction> pairs;
    /// The coefficient oracle only: each stored pair's coupling errors (its
    /// gPu, gPv, gQu, gQv, 4 floats per pair, parallel to `pairs`), which
    /// the links do not hold; restorePairs gives them back, so later passes
    /// re-weigh them by the current solution (oracles/coefficient_oracle.h).
    std::vector<float> pairErrors;
    LinkSet links;
    /// Coupling blocks of a list of interactions (bases/basis.h): pair i's
    /// floats are data[at[i], at[i + 1]); empty for a basis without blocks.
    struct CouplingBlocks {
        std::vector<float> data;
        std::vector<std::size_t> at;  ///< pairs + 1 offsets
        std::span<const float> of(std::size_t i) const {
            return at.empty() ? std::span<const float>()
                              : std::span<const float>(data.data() + at[i], at[i + 1] - at[i]);
        }
    };
    /// The coupling blocks of the last expanded pairs, by (p, q) in key
    /// order: a Galerkin basis reuses those of the pairs that survive a
    /// refinement pass with the same visibility class (galerkin.cpp), as
    /// their blocks depend on nothing else.
    struct CouplingCache {
        struct Entry {
            std::uint64_t key = 0;  ///< p << 32 | q
            std::uint8_t vis = 0;
            std::uint32_t pair = 0;  ///< index in `blocks`
        };
        std::vector<Entry> entries;
        CouplingBlocks blocks;
        std::size_t reused = 0;  ///< blocks taken from the cache, all passes
        void store(std::span<const Interaction> pairs, CouplingBlocks&& b);
        /// The blocks of (p, q, vis), or an empty span.
        std::span<const float> find(const Interaction& c) const;
    } couplingCache;
    bool linked = false;        ///< initial links exist
    /// HierarchicalOptions::contactSplit done (or not asked): splits made
    /// along contact lines and the seconds it took.
    bool contactsSplit = false;
    std::int64_t contactSplits = 0;
    double contactSeconds = 0.0;
    /// Per element, after the contact split or hierarchical-dm's split
    /// (else empty): 1 where the element lies wholly under a solid resting
    /// on its patch (the floor under a box open at the bottom), so that it
    /// neither gathers nor shoots, and the vertex values and the final
    /// gather leave it out (markHiddenElements in hierarchical_solver.cpp).
    /// Children inherit it.
    std::vector<std::uint8_t> hidden;
    /// With `hidden`: per element, the area of its leaves that are not
    /// hidden. An element holding hidden area is a source of the radiosity
    /// of its exposed part (its children's mean weighted by exposedArea),
    /// and what it gathers, the mean over all of its area of an irradiance
    /// that is zero on the hidden part, is handed to the exposed part alone
    /// (scaled by area / exposedArea): else a link to it counts the hidden
    /// area twice, once in the source's mean and once in the shadow rays
    /// that end under the solid.
    ///
    /// An element with no hidden area below it has exactly its own area
    /// here (markHiddenElements), so holdsHidden() is exact, not a
    /// comparison of rounded sums.
    ///
    /// The links of such an element carry the exposed part's transport
    /// alone: their shadow rays start and end on exposed parts
    /// (exposed_sampling.h) and their visible fraction is multiplied by the
    /// exact exposedFraction of each end. Sampling the hidden part instead
    /// let the rays' estimate of how much of the element is hidden decide
    /// the transport, and dividing that estimate by the exact exposed
    /// fraction amplified its error by area / exposedArea: on office3's
    /// floor, under a carpet 0.76 mm above it (exposed 0.005 of 20.9 m^2),
    /// links whose rays were all blocked kept a difference estimate of a few
    /// percent, and the floor reflected 570 times what it received.
    std::vector<double> exposedArea;
    /// Does e hold hidden area (some of it, or all)?
    bool holdsHidden(int e) const {
        return !exposedArea.empty() && exposedArea[std::size_t(e)] < tree.area(e);
    }
    /// exposedArea[e] / area(e): 1 where e holds no hidden area.
    double exposedFraction(int e) const {
        return holdsHidden(e) ? exposedArea[std::size_t(e)] / tree.area(e) : 1.0;
    }
    /// area(e) / exposedArea[e] where e holds some hidden area and some
    /// exposed, else 1.
    double exposedScale(int e) const {
        if (!holdsHidden(e)) return 1.0;
        const double x = exposedArea[std::size_t(e)];
        return x > 0.0 ? tree.area(e) / x : 1.0;
    }
    std::int64_t hiddenElements = 0;
    double hiddenArea = 0.0;
    bool isHidden(int e) const { return !hidden.empty() && hidden[std::size_t(e)] != 0; }
    bool solveBounds = false;   ///< radiosity bounds are part of the solve
    bool boundsSolved = false;  ///< Blo / Bhi hold a solution
    bool linkRanges = false;    ///< links carry [lo, hi] ranges
    /// Of the oracle: one pass suffices; it reads bounds between passes.
    bool singlePass = false, boundsBetweenPasses = false;

    // Per patch.
    std::vector<Color> rho, emit;
    std::vector<std::uint8_t> twoSided;

    /// What the solve and the oracles read of a node's surface. Code outside
    /// these accessors does not go from a node to its patch for material or
    /// orientation, so that a node over many patches (a cluster, Smits, Arvo
    /// and Greenberg 1994; Sillion 1995) needs its own answers here and
    /// nowhere else. A surface node answers with its patch's values, a
    /// cluster with its members' area-weighted means (clusters.cpp).
    const Color& reflectance(int e) const {
        const int p = tree.patch(e);
        return p >= 0 ? rho[p] : clusterRho[e];
    }
    const Color& emission(int e) const {
        const int p = tree.patch(e);
        return p >= 0 ? emit[p] : clusterEmit[e];
    }
    /// A cluster is not a surface: it has no side (false).
    bool isTwoSided(int e) const {
        const int p = tree.patch(e);
        return p >= 0 && twoSided[p] != 0;
    }
    /// The plane frame of a surface node (its patch's); local coordinates,
    /// the linear push and the links' gradients are in it. Not of a cluster.
    const Frame& frame(int e) const { return scene.patches[tree.patch(e)].frame; }
    /// Of a cluster, by element id (clusters come first): its members' mean
    /// reflectance and emission, and the fraction of its area it shows in
    /// the mean over all directions (1/4 of a one-sided member, 1/2 of a
    /// two-sided one; Sillion 1995's isotropic cluster).
    std::vector<Color> clusterRho, clusterEmit;
    std::vector<double> clusterCosine;
    /// Per directed link received by a cluster: A_r / sum_m A_m cos+(n_m, w),
    /// the share a member m of receiver r gets per unit of its projected area
    /// toward the source (0 for links received by surfaces). clusters.cpp.
    std::vector<float> clusterShare;
    // Per element (all levels).
    std::vector<Color> B, H, Blo, Bhi;
    /// Per element, the basis's coefficients beyond the means B and H
    /// (hierarchy/src/bases/): `coefSize` colours of its radiosity (coefB)
    /// and of its gathered irradiance (coefH), element e's from
    /// [e * coefSize]. None in the constant basis; the linear push's are
    /// listed in linear_push_basis.h, a Galerkin basis's in galerkin_basis.h.
    int coefSize = 0;
    std::vector<Color> coefB, coefH;
    Color* bCoef(int e) { return coefB.data() + std::size_t(e) * std::size_t(coefSize); }
    const Color* bCoef(int e) const {
        return coefB.data() + std::size_t(e) * std::size_t(coefSize);
    }
    Color* hCoef(int e) { return coefH.data() + std::size_t(e) * std::size_t(coefSize); }
    const Color* hCoef(int e) const {
        return coefH.data() + std::size_t(e) * std::size_t(coefSize);
    }
    /// Per element, of a Galerkin basis (bases/galerkin_basis.h): its
    /// orthonormalisation G and its two-scale relation T to its parent
    /// (polynomial_basis.h), n x n each for n = coefSize + 1; empty in the
    /// other bases. initElementBases fills them from element `first` on.
    std::vector<double> basisG, basisT;
    /// Distinct for every state of a process: the key under which per-thread
    /// scratch (galerkin.cpp's source cells) remembers what it computed for
    /// which state's elements, which never change once made.
    std::uint64_t serial = 0;
    /// Per element, of a Galerkin basis: the shape of its basis. A quad is
    /// Tensor if it is a patch root or a bilinear quarter of a Tensor quad;
    /// a quad cut by a line (hierarchical-dm's splits) is a Polygon, so that
    /// its basis, P_k, restricts exactly to its children.
    std::vector<BasisShape> basisShape;
    /// Per element, of a Galerkin basis: the first moments (1/A) int_e phi_j
    /// (y - c) dA of its functions j = 1..n-1 in the patch frame (c its
    /// centroid), n - 1 at [e * (n - 1)]; the final gather's source term
    /// (source_moments.h) reads a source's first moment from them.
    std::vector<Vec2> basisMoment;
    void initElementBases(std::size_t first);
    /// A Galerkin basis's solution on the leaves as Lagrange cells of its
    /// degree (mesh_ho.vtu; galerkin.cpp): point data radiosity, cell data
    /// patch_id, element_id, level. Empty in the constant basis. With
    /// depth >= 0, the cut of the trees at that level instead: each leaf
    /// above it, else its ancestor at `depth` with the pulled coefficients.
    LagrangeMesh lagrangeMesh(int depth = -1) const;
    /// HierarchicalSolver::couplingResidual (galerkin.cpp).
    CouplingResidual couplingResidual(std::uint32_t link, int receiverRule,
                                      int sourceCells) const;
    /// Per element: centroid in its patch frame.
    std::vector<Vec2> local;
    /// Per element: the smallest and largest leaf radiosity below it (the
    /// variation of B over a source, for the bounds oracle).
    std::vector<Color> Bmin, Bmax;
    /// Per patch: its elements in id order, [patchElemOffset[p], patchElemOffset[p+1]).
    std::vector<std::uint32_t> patchElemOffset, patchElems;

    // Scales that make every threshold relative.
    double diameter = 0.0;
    double minArea = 0.0;     ///< A_eps
    double powerScale = 0.0;  ///< largest channel of the emitted power
    double emittedSum = 0.0;  ///< sum over channels of the emitted power (residual norm)
    double shaftBuildTol = 0.0;
    double totalArea = 0.0;  ///< of all patches

    // Counters.
    std::uint64_t rays = 0, shaftTests = 0, shaftCulled = 0, evaluations = 0;
    /// Accepted links whose quadrature estimate exceeded the tolerance at
    /// the options' depth (integrated deeper), and of those the ones still
    /// over it at the deepest: refined (if they may split) where the unmet
    /// error matters at the oracle's tolerance, else kept with their
    /// estimate.
    std::uint64_t quadratureDeepened = 0, quadratureRefined = 0, quadratureKept = 0;
    double refineSeconds = 0.0, solveSeconds = 0.0, embreeSeconds = 0.0, evalSeconds = 0.0;
    int passes = 0, iterations = 0, boundsIterations = 0;
    double lastChange = 0.0;
    double residualValue = 0.0;  ///< relative residual after the last solve
    EnergyReport energyValue;    ///< energy balance after the last solve
    std::size_t initialCandidates = 0, initialLinks = 0;
    std::vector<PassRecord> history;

    // refinement.cpp
    std::size_t refinePass();
    /// The initial interactions: facing patch pairs, in (p, q) order.
    std::vector<Interaction> initialCandidatePairs() const;
    /// Does node e gather (non-black, or an emitter, kept for the energy
    /// balance)?
    bool gathers(int e) const {
        return maxComponent(reflectance(e)) > 0.0 || maxComponent(emission(e)) > 0.0;
    }
    /// The directed links of `accepted` (the pairs a pass accepted, in
    /// order) into `links`, sorted by receiver, and `accepted` into `pairs`.
    void expandLinks(std::vector<Interaction>&& accepted);
    /// `pairs` as Interactions, F and ranges from their links.
    std::vector<Interaction> restorePairs() const;
    bool boundsCurrent = false;  ///< Blo / Bhi solved over the current links
    bool canSplit(int e) const { return tree.area(e) > minArea && tree.level(e) < 250; }
    /// Split the larger of p and q that may still be split (Hanrahan et al.:
    /// the one with the larger form factor); Accept if neither may.
    LinkDecision chooseSplit(int p, int q) const;

    // clusters.cpp (Smits, Arvo and Greenberg 1994; Sillion 1995)
    void initClusters();
    /// Bounding sphere of node e (centre, radius).
    double nodeRadius(int e) const;
    /// After expandLinks: clusterShare of the links clusters receive.
    void prepareClusterLinks();
    /// Per patch, the irradiance its cluster ancestors gathered, handed to it
    /// by its orientation toward each source: over a link from source s
    /// received by cluster a, member m gets F B_s A_a cos+(n_m, w) /
    /// sum_m' A_m' cos+(n_m', w), w toward s, so that the members receive
    /// exactly the power the link carries. The solve adds it to H[root(p)].
    void clusterIrradiance(std::vector<Color>& Hc) const;
    /// Every cluster's B (and bounds) as the area-weighted mean of its
    /// children's, children first.
    void clusterPull();
    /// For the radiosity bounds, per directed link received by a cluster:
    /// A_r over the upper bound of its projected area toward the source
    /// (cluster_links.h, projectedAreaUpper; 0 for links received by
    /// surfaces).
    std::vector<float> clusterUpperShares() const;
    /// What a patch's cluster ancestors' links bring to it, for the bounds:
    /// `h` an upper bound of the irradiance at any point of it, `k` the sum
    /// of the links' upper point form factors, `bright` the largest source
    /// upper radiosity among them (per channel), so that the bounds solve
    /// can count them in its budget as one item of capacity k and
    /// brightness `bright` (a relaxation of the links taken one by one).
    struct ClusterUpper {
        Color h{0.0};
        double k = 0.0;
        Color bright{0.0};
    };
    /// Per patch, that of its cluster ancestors' links, from the sources'
    /// upper radiosity `sourceHi`: the link's upper form factor, times the
    /// share above, times the patch's largest cosine toward the source's
    /// sphere, so that a member turned toward the source gets its own bound,
    /// not the cluster's mean (the lower bound of a cluster link is 0).
    void clusterIrradianceUpper(std::span<const float> upperShare, std::span<const Color> sourceHi,
                                std::vector<ClusterUpper>& Hc) const;
    /// Every cluster's B_lo and B_hi as the minimum and maximum of its
    /// children's, children first.
    void clusterPullBounds();
    /// The initial links with clusters: the root cluster with itself.
    std::vector<Interaction> clusterInitialLinks() const;

    // solve.cpp
    void growElementArrays();
    void buildPatchElements();
    int solveRadiosity();
    template <class Basis>
    int solveRadiosity(Basis);
    int solveRadiosityBounds();
    /// Residual and energy balance of the current solution (sets
    /// residualValue and energyValue; overwrites H).
    void diagnose();
    template <class Basis>
    void diagnose(Basis);

    // row_gain.cpp
    /// Every visible leaf's LeafGain, as the solve's basis pushes a radiosity
    /// of 1 on every element down (B, H and the coefficients are restored).
    std::vector<LeafGain> leafGains();
    /// The `most` largest links the leaf gathers over, its ancestors'
    /// included: form factor, source (file:line) and visibility.
    std::string describeLeafLinks(int leaf, int most) const;
    /// For the divergence error: "; the largest ... is G at file:line (its
    /// largest links)" for the leaf of largest gain if that is at least 1,
    /// else empty.
    std::string largestGainNote();

    // hierarchy_output.cpp
    MeshSolution leafSolution(bool withStats) const;
    /// Radiosity at the vertices of `sol` (the leaf mesh of `leaves`): the
    /// area-weighted mean over the leaves at a vertex of each leaf's
    /// radiosity E + rho h(x), from the irradiance pushed down to it in the
    /// solve's basis (with the linear push h + g . (x - c)), not of its
    /// constant value; so a vertex at a patch's edge or a crease is
    /// extrapolated, not averaged towards the element centres. Needs the
    /// gathered irradiance of the current B.
    std::vector<Color> linearVertexRadiosity(const MeshSolution& sol,
                                             const std::vector<int>& leaves) const;
    template <class Basis>
    std::vector<Color> vertexRadiosity(const MeshSolution& sol,
                                       const std::vector<int>& leaves) const;
    PolyData linksPolyData() const;
    /// clusters.vtp: every cluster as its box (six quads), cell data level,
    /// members, area, links (directed links at it, either end), element_id
    /// and radiosity (its members' mean). Empty without clusters.
    PolyData clustersPolyData() const;
    nlohmann::json statsJson() const;
};

}  // namespace hrad::hierarchy
