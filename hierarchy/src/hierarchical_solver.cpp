#include <hrad/core/compute_arena.h>
#include <hrad/core/error.h>
#include <hrad/core/far_field.h>
#include <hrad/core/form_factor.h>
#include <hrad/core/lambert_kernel.h>
#include <hrad/core/log.h>
#include <hrad/core/sampling.h>
#include <hrad/core/weighted_visibility.h>
#include <hrad/discontinuity/discontinuity.h>
#include <hrad/hierarchy/hierarchical_solver.h>
#include <hrad/hierarchy/hierarchy_state.h>

#include "bases/bases.h"
#include "cluster_links.h"
#include "oracles/oracles.h"
#include "source_moments.h"

#include <tbb/parallel_for.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>

namespace hrad::hierarchy {

namespace {

using Clock = std::chrono::steady_clock;

void checkOptions(const HierarchicalOptions& o) {
    auto fail = [](const std::string& what) { throw Error("hierarchical radiosity: " + what); };
    if (!OracleList::with(o.oracle, [](auto) {}))
        fail(fmt::format("unknown oracle {}", int(o.oracle)));
    OracleList::forEach([&](auto oracle) { oracle.check(o); });
    if (!(o.minAreaRelative >= 0.0))
        fail(fmt::format("minimum relative area must be >= 0 (got {})", o.minAreaRelative));
    if (o.shadowRays < 0) fail(fmt::format("shadow rays must be >= 0 (got {})", o.shadowRays));
    if (o.quadratureDepth < 0 || o.quadratureDepth > 20)
        fail(fmt::format("quadrature depth must be in [0, 20] (got {})", o.quadratureDepth));
    if (!(o.quadratureTolerance > 0.0))
        fail(fmt::format("quadrature tolerance must be positive (got {})", o.quadratureTolerance));
    if (!(o.farFieldTolerance >= 0.0 && o.farFieldTolerance <= 0.1))
        fail(fmt::format("far-field tolerance must be in [0, 0.1] (got {})", o.farFieldTolerance));
    if (o.maxPasses < 1) fail(fmt::format("max passes must be >= 1 (got {})", o.maxPasses));
    if (!(o.solveTolerance > 0.0))
        fail(fmt::format("solve tolerance must be positive (got {})", o.solveTolerance));
    if (o.maxIterations < 1)
        fail(fmt::format("max iterations must be >= 1 (got {})", o.maxIterations));
    if (o.threads < 0) fail(fmt::format("threads must be >= 0 (got {})", o.threads));
    if (o.finalGatherRays < 1)
        fail(fmt::format("final gather rays must be >= 1 (got {})", o.finalGatherRays));
}

int arenaThreads(const HierarchicalOptions& o) {
    checkOptions(o);
    return o.threads > 0 ? o.threads : tbb::task_arena::automatic;
}

/// The options with clustering switched on where the patch count asks for
/// it (clusterAbovePatches).
HierarchicalOptions withAutomaticClustering(HierarchicalOptions o, const Scene& scene) {
    if (o.clusterAbovePatches > 0 && scene.patches.size() >= o.clusterAbovePatches)
        o.clustering = true;
    return o;
}

/// Is point x of a one-sided patch (frame f) enclosed by the solids around
/// it: does every one of a fan of cosine-weighted directions (fixed, for
/// any thread count) hit the back of a one-sided patch first?
bool enclosed(const HierarchyState& st, int patch, const Frame& f, Vec3 x) {
    constexpr int kDirections = 8;
    const Vec3 o = x + st.vis.epsilon() * f.n;
    for (int k = 0; k < kDirections; ++k) {
        const double r = std::sqrt((k + 0.5) / kDirections);
        const double phi = 2.0 * kPi * 0.618033988749895 * k;
        const Vec3 d = r * std::cos(phi) * f.u + r * std::sin(phi) * f.v +
                       std::sqrt(std::max(0.0, 1.0 - r * r)) * f.n;
        const RayHit h = st.vis.intersect(o, d, patch);
        if (h.patch < 0 || st.twoSided[h.patch] ||
            glm::dot(st.scene.patches[h.patch].frame.n, d) <= 0.0)
            return false;
    }
    return true;
}

/// After the contact split, the leaves of the patches that D0 segments cut
/// which lie wholly under a solid resting on the patch (the floor under a
/// box open at the bottom, the part of a wall inside a box that pierces
/// it): their centroid and the midpoints between it and each corner are
/// all enclosed. Such an element receives nothing and sends nothing; left
/// in the solve it only costs links, and at the vertices it shares with the
/// exposed floor along the contact line its zero radiosity would be
/// averaged in (a floor 90% too dark there). Baum, Mann, Smith and Winget
/// 1991 remove such hidden parts from the patches for the same reason.
void markHiddenElements(HierarchyState& st, const dm::DiscontinuitySet& set) {
    st.hidden.assign(std::size_t(st.tree.size()), 0);
    std::vector<Vec3> poly;
    for (int e : st.tree.leaves()) {
        const int p = st.tree.patch(e);
        if (p < 0 || std::size_t(p) >= set.perPatch.size() || set.perPatch[p].empty() ||
            st.twoSided[p])
            continue;
        const Frame& f = st.scene.patches[p].frame;
        const Vec3 c = st.tree.centroid(e);
        bool all = enclosed(st, p, f, c);
        st.tree.polygon(e, poly);
        for (std::size_t i = 0; all && i < poly.size(); ++i)
            all = enclosed(st, p, f, 0.5 * (c + poly[i]));
        if (!all) continue;
        st.hidden[std::size_t(e)] = 1;
        ++st.hiddenElements;
        st.hiddenArea += st.tree.area(e);
    }
    // The exposed area of every element, leaves up (children come after
    // their parent).
    st.exposedArea.assign(std::size_t(st.tree.size()), 0.0);
    for (int e = st.tree.size() - 1; e >= 0; --e) {
        if (st.tree.isLeaf(e)) {
            st.exposedArea[std::size_t(e)] = st.hidden[std::size_t(e)] ? 0.0 : st.tree.area(e);
            continue;
        }
        double x = 0.0;
        bool whole = true;
        for (int c = st.tree.firstChild(e); c < st.tree.firstChild(e) + st.tree.childCount(e); ++c) {
            x += st.exposedArea[std::size_t(c)];
            whole = whole && !st.holdsHidden(c);
        }
        // Exactly its area where nothing below it is hidden (holdsHidden).
        st.exposedArea[std::size_t(e)] = whole ? st.tree.area(e) : x;
    }
}

/// HierarchicalOptions::contactSplit: the element trees split along the
/// supporting lines of the scene's D0 segments before the first refinement,
/// once. A line through a contact segment is the trace of the standing
/// face's plane on the floor, and the 2D BSP cuts every element the segment
/// crosses along the whole line (ElementTree::splitAlongSegments; the first
/// segment the whole floor), so the floor elements before the face mostly
/// end at its plane: the face no longer gathers the mean of an element
/// whose other part it cannot see (the floor under the block, or beside it
/// in its shadow). Cutting only small elements along the segment leaves
/// most of that bias (-0.5% on the Cornell box against -0.12%). On by
/// default (HierarchicalOptions::contactSplit).
void splitAtContacts(HierarchyState& st) {
    if (st.contactsSplit || st.linked) return;
    st.contactsSplit = true;
    if (!st.opts.contactSplit) return;
    const auto t0 = Clock::now();
    dm::DiscontinuityOptions o;
    o.wedges = false;
    o.progress = st.opts.progress;
    const dm::DiscontinuitySet set = dm::computeContacts(st.scene, o);
    std::int64_t n = 0;
    std::vector<std::array<Vec2, 2>> segs;
    for (std::size_t p = 0; p < set.perPatch.size(); ++p) {
        if (set.perPatch[p].empty()) continue;
        segs.clear();
        for (const auto& d : set.perPatch[p]) segs.push_back({d.a, d.b});
        n += st.tree.splitAlongSegments(int(p), segs, st.minArea);
    }
    if (n > 0) {
        st.growElementArrays();
        st.buildPatchElements();
    }
    markHiddenElements(st, set);
    st.contactSplits = n;
    st.contactSeconds = std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace

HierarchyState::HierarchyState(const Scene& sc, const Visibility& v, const HierarchicalOptions& o)
    : scene(sc),
      vis(v),
      opts(withAutomaticClustering(o, sc)),
      arena(computeArena(arenaThreads(o))),
      tree(opts.clustering ? ElementTree(sc, buildClusterBvh(sc)) : ElementTree(sc)),
      bvh(sc) {
    // The final gather re-evaluates links to their source's polygon; cluster
    // sources have none.
    if (opts.clustering) opts.finalGather = false;
    static std::atomic<std::uint64_t> states{0};
    serial = ++states;
    diameter = std::max(scene.diameter(), 1e-300);
    minArea = opts.minAreaRelative * diameter * diameter;
    shaftBuildTol = 1e-9 * diameter;
    const Color power = scene.emittedPower();
    powerScale = maxComponent(power);
    emittedSum = power.x + power.y + power.z;
    withOracle(opts.oracle, [&](auto oracle) {
        using O = decltype(oracle);
        solveBounds = O::kSolvesBounds || opts.alwaysSolveBounds;
        singlePass = O::kSinglePass;
        boundsBetweenPasses = O::readsBoundsBetweenPasses(opts);
    });
    linkRanges = solveBounds;
    const int np = int(scene.patches.size());
    rho.resize(np);
    emit.resize(np);
    twoSided.resize(np);
    for (int p = 0; p < np; ++p) totalArea += scene.patches[p].area;
    for (int p = 0; p < np; ++p) {
        const Material& m = scene.material(scene.patches[p]);
        rho[p] = m.reflectance;
        emit[p] = m.exitance();
        twoSided[p] = m.twoSided ? 1 : 0;
    }
    initClusters();
    const std::size_t n = std::size_t(tree.size());
    B.resize(n);
    local.resize(n, Vec2(0.0));
    for (int e = 0; e < int(n); ++e) {
        B[e] = emission(e);
        if (tree.kind(e) == ElementTree::Kind::Surface)
            local[e] = frame(e).toLocal(tree.centroid(e));
    }
    Blo = B;
    Bhi = B;
    Bmin = B;
    Bmax = B;
    H.assign(n, Color(0.0));
    withBasis(opts, [&](auto basis) {
        coefSize = decltype(basis)::coefficients(opts);
        links.couplingSize = decltype(basis)::coupling(opts);
    });
    coefB.assign(n * std::size_t(coefSize), Color(0.0));
    coefH.assign(n * std::size_t(coefSize), Color(0.0));
    initElementBases(0);
    links.offset.assign(n + 1, 0);
    buildPatchElements();
}

HierarchicalSolver::HierarchicalSolver(const Scene& scene, const Visibility& vis,
                                       const HierarchicalOptions& opts)
    : s_(std::make_unique<HierarchyState>(scene, vis, opts)) {}

HierarchicalSolver::~HierarchicalSolver() = default;

std::size_t HierarchicalSolver::refine() {
    std::size_t n = 0;
    s_->arena.execute([&] {
        splitAtContacts(*s_);
        n = s_->refinePass();
    });
    return n;
}

int HierarchicalSolver::solve() {
    int it = 0;
    s_->arena.execute([&] {
        const auto t0 = Clock::now();
        it = s_->solveRadiosity();
        s_->iterations += it;
        if (s_->solveBounds) {
            s_->boundsIterations += s_->solveRadiosityBounds();
            s_->boundsCurrent = true;
        }
        s_->diagnose();
        s_->solveSeconds += std::chrono::duration<double>(Clock::now() - t0).count();
    });
    return it;
}

void HierarchicalSolver::run(const HierarchicalPassCallback& onPass) {
    HierarchyState& st = *s_;
    st.arena.execute([&] {
        splitAtContacts(st);
        for (int pass = 0; pass < st.opts.maxPasses; ++pass) {
            PassRecord rec;
            rec.pass = pass;
            const std::uint64_t rays0 = st.rays;
            const auto t0 = Clock::now();
            rec.linksSplit = st.refinePass();
            const auto t1 = Clock::now();
            rec.refineSeconds = std::chrono::duration<double>(t1 - t0).count();
            if (pass > 0 && rec.linksSplit == 0) break;  // no link changed: converged
            rec.iterations = st.solveRadiosity();
            st.iterations += rec.iterations;
            rec.change = st.lastChange;
            st.boundsCurrent = false;
            // Bounds between passes only where something reads them.
            if (st.solveBounds && (st.boundsBetweenPasses || onPass)) {
                rec.boundsIterations = st.solveRadiosityBounds();
                st.boundsIterations += rec.boundsIterations;
                st.boundsCurrent = true;
            }
            const auto t2 = Clock::now();
            rec.solveSeconds = std::chrono::duration<double>(t2 - t1).count();
            st.solveSeconds += rec.solveSeconds;
            rec.rays = st.rays - rays0;
            rec.links = st.links.size();
            rec.elements = std::size_t(st.tree.size());
            rec.leaves = st.tree.leaves().size();
            st.passes = pass + 1;
            st.history.push_back(rec);
            log().info("hierarchical pass {}: {} links split, {} links, {} leaves, {} sweeps", pass,
                       rec.linksSplit, rec.links, rec.leaves, rec.iterations);
            if (onPass) {
                st.diagnose();
                onPass(st.leafSolution(true), pass);
            }
            if (st.singlePass) break;  // geometry only: nothing changes
        }
        if (st.solveBounds && !st.boundsCurrent) {
            const auto t0 = Clock::now();
            st.boundsIterations += st.solveRadiosityBounds();
            st.boundsCurrent = true;
            st.solveSeconds += std::chrono::duration<double>(Clock::now() - t0).count();
        }
        st.diagnose();
    });
}

const ElementTree& HierarchicalSolver::elements() const {
    return s_->tree;
}
const LinkSet& HierarchicalSolver::links() const {
    return s_->links;
}
std::span<const Color> HierarchicalSolver::radiosity() const {
    return s_->B;
}
std::span<const Color> HierarchicalSolver::radiosityLower() const {
    return s_->Blo;
}
std::span<const Color> HierarchicalSolver::radiosityUpper() const {
    return s_->Bhi;
}
bool HierarchicalSolver::hasBounds() const {
    return s_->boundsSolved;
}

Color HierarchicalSolver::radiosityAt(int patch, Vec3 x) const {
    return s_->B[s_->tree.locate(patch, x)];
}

int HierarchicalSolver::splitAlongSegments(int patch,
                                           std::span<const std::array<Vec2, 2>> segments) {
    HierarchyState& st = *s_;
    if (st.linked)
        throw Error(
            "hierarchical radiosity: element trees can only be split along "
            "discontinuities before the first refinement");
    HRAD_ASSERT(patch >= 0 && patch < st.tree.patchCount(), "patch {} out of range", patch);
    const int n = st.tree.splitAlongSegments(patch, segments, st.minArea);
    st.growElementArrays();
    st.buildPatchElements();
    return n;
}

void HierarchicalSolver::markHidden(const dm::DiscontinuitySet& set) {
    HierarchyState& st = *s_;
    if (st.linked)
        throw Error(
            "hierarchical radiosity: hidden elements can only be marked before the first "
            "refinement");
    markHiddenElements(st, set);
}

std::int64_t HierarchicalSolver::splitAlongSegments(
    std::span<const std::vector<std::array<Vec2, 2>>> perPatch) {
    HierarchyState& st = *s_;
    if (st.linked)
        throw Error(
            "hierarchical radiosity: element trees can only be split along "
            "discontinuities before the first refinement");
    HRAD_ASSERT(perPatch.size() <= std::size_t(st.tree.patchCount()), "{} patches of segments",
                perPatch.size());
    std::int64_t n = 0;
    for (std::size_t p = 0; p < perPatch.size(); ++p)
        if (!perPatch[p].empty()) n += st.tree.splitAlongSegments(int(p), perPatch[p], st.minArea);
    st.growElementArrays();
    st.buildPatchElements();
    return n;
}

std::vector<Color> pulledUp(const ElementTree& t, std::span<const int> leaves,
                            std::span<const Color> leafValues,
                            std::span<const double> exposedArea) {
    std::vector<Color> b(std::size_t(t.size()), Color(0.0));
    for (std::size_t i = 0; i < leaves.size(); ++i) b[leaves[i]] = leafValues[i];
    // Children have larger ids than their parents: pull up in reverse.
    for (int e = t.size() - 1; e >= 0; --e) {
        if (t.isLeaf(e)) continue;
        Color sum(0.0);
        double area = 0.0;
        for (int c = t.firstChild(e); c < t.firstChild(e) + t.childCount(e); ++c) {
            const double a = exposedArea.empty() ? t.area(c) : exposedArea[std::size_t(c)];
            sum += a * b[c];
            area += a;
        }
        b[e] = area > 0.0 ? sum / area : Color(0.0);
    }
    return b;
}

std::span<const double> HierarchicalSolver::exposedAreas() const {
    return s_->exposedArea;
}

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The links a gather at a point of leaf `leaf` evaluates itself, in
// gatherAt's order (the leaf's, then each ancestor's, each in link order),
// without those it reads from a field of `folded`: all the links of the
// elements below the deepest element with a field on the leaf's path, then
// that field's FoldedGather::unfoldedAbove.
struct PathLinks {
    std::vector<int> below;  ///< the elements below the field with links, leaf first
    int field = -1;          ///< the deepest element with a field on the path, or -1
    std::span<const std::uint32_t> above;
    std::uint64_t total = 0;   ///< links of the path, folded ones included
    std::uint64_t atLeaf = 0;  ///< of them, the leaf's
    std::uint64_t evaluated = 0;

    PathLinks(const HierarchyState& st, const FoldedGather* folded, int leaf) {
        const ElementTree& t = st.tree;
        const LinkSet& L = st.links;
        for (int e = leaf; e >= 0; e = t.parent(e)) {
            if (e + 1 >= int(L.offset.size())) continue;
            const std::uint64_t n = L.offset[e + 1] - L.offset[e];
            total += n;
            if (e == leaf) atLeaf = n;
            if (field >= 0) continue;
            if (folded && folded->hasField(e)) {
                field = e;
                above = folded->unfoldedAbove(e);
                evaluated += above.size();
            } else if (n > 0) {
                below.push_back(e);
                evaluated += n;
            }
        }
    }
    /// f(l) for every link evaluated, in order.
    template <class F>
    void forEach(const LinkSet& L, F&& f) const {
        for (const int e : below)
            for (std::uint32_t l = L.offset[e]; l < L.offset[e + 1]; ++l) f(l);
        for (const std::uint32_t l : above) f(l);
    }
};

// Link l's visible fraction: its F over the unoccluded factor it was taken
// against, clamped to [0, 1]; -1 where that factor is 0 or l's receiver is a
// cluster (the gather takes those links' F as it is). An element source:
// Lambert's factor from the receiver's centroid, or where that sees the
// source edge-on or from behind, the mean of the factors from its centroid
// and its corners. A cluster at the source: the factor of the link's ends
// (clusterLinkUnoccluded), whose fraction the elements reached through the
// link share.
double linkVisibleFraction(const HierarchyState& st, std::uint32_t l, std::vector<Vec3>& poly,
                           std::vector<Vec3>& rpoly) {
    const ElementTree& t = st.tree;
    const LinkSet& L = st.links;
    const int r = L.receiver[l], s = L.source[l];
    if (t.kind(r) == ElementTree::Kind::Cluster) return -1.0;
    double Fc = 0.0;
    if (t.kind(s) == ElementTree::Kind::Cluster) {
        Fc = clusterLinkUnoccluded(st, r, s);
    } else {
        t.polygon(s, poly);
        const Vec3 rn = st.frame(r).n, sn = st.frame(s).n;
        Fc = pointPolygonFormFactor(t.centroid(r), rn, poly, sn, st.isTwoSided(s));
        if (!(Fc > 0.0)) {
            t.polygon(r, rpoly);
            double sum = 0.0;
            for (const Vec3& y : rpoly) {
                const double f = pointPolygonFormFactor(y, rn, poly, sn, st.isTwoSided(s));
                if (f > 0.0 && std::isfinite(f)) sum += f;
            }
            Fc = sum / double(rpoly.size() + 1);
        }
    }
    // The link's factor is a mean over all of the receiver; a point of it
    // is on its exposed part (HierarchyState::exposedScale).
    return Fc > 0.0 ? std::clamp(double(L.formFactor[l]) * st.exposedScale(r) / Fc, 0.0, 1.0)
                    : -1.0;
}
}  // namespace

Color HierarchicalSolver::gatherAt(int patch, Vec3 x, bool reflectedOnly, int shadowRays,
                                   std::uint64_t seed, std::uint64_t& rays, double descendFactor,
                                   std::span<const Color> sourceB, double sampledShare,
                                   int maxSampled, std::span<const double> linkFractions,
                                   std::span<const double> linkFactors,
                                   int maxOpenedClusters, GatherCounts* counts,
                                   const FoldedGather* folded) const {
    const HierarchyState& st = *s_;
    const ElementTree& t = st.tree;
    const LinkSet& L = st.links;
    const Vec3 n = st.scene.patches[patch].normal();
    if (counts) counts->points += 1;
    std::vector<Vec3> poly, pts;
    std::vector<SegmentQuery> q;
    std::vector<std::uint8_t> blocked;
    Color h(0.0);
    auto sourceValue = [&](int s) {
        Color b = sourceB.empty() ? st.B[s] : sourceB[s];
        if (reflectedOnly) b -= st.emission(s);
        return b;
    };
    // The sources x gathers from, in the order of the links: where x sees s
    // at a large factor and the solution resolves s further, its children
    // (whose factors sum to s's) carry their own radiosity.
    struct Source {
        int s;
        std::uint32_t link;
        bool full, cluster;
        double F;
        Vec3 w;  // unit direction to a cluster source
        Color b;
    };
    std::vector<Source> sources;
    // A cluster source has no polygon: its point factor (cluster_links.h,
    // with x as a point receiver), and the unit direction to it; 0 where
    // its centre is x.
    auto clusterPointFactor = [&](int s, Vec3& w) {
        const Vec3 d = t.centroid(s) - x;
        const double r2 = glm::dot(d, d);
        if (!(r2 > 0.0)) return 0.0;
        w = d / std::sqrt(r2);
        const double k = st.opts.clusterKind == ClusterKind::Oriented
                             ? clusterFactor(st, s, projectedArea(st, s, -w))
                             : st.clusterCosine[s];
        return std::min(1.0, t.area(s) * k * std::max(glm::dot(n, w), 0.0) / (kPi * r2));
    };
    // The clusters that may open (maxOpenedClusters): best first by their
    // point factor, at most that many; `allOpen` when fewer were reached,
    // so that the gather is then the unlimited one, bit for bit. Below a
    // floor amid thousands of boxes every large cluster of the room seen
    // from x has a factor above descendFactor, and opening them all costs
    // hundreds of cluster visits per point.
    const int leaf = t.locate(patch, x);
    // The links x evaluates, without those it reads from a field.
    const PathLinks path(st, folded, leaf);
    std::vector<int> opened;
    bool allOpen = true;
    if (maxOpenedClusters > 0 && t.clusterCount() > 0) {
        std::vector<std::pair<double, int>> heap;
        auto offer = [&](int s) {
            if (t.kind(s) != ElementTree::Kind::Cluster || t.isLeaf(s)) return;
            Vec3 w;
            const double F = clusterPointFactor(s, w);
            if (F > descendFactor) {
                heap.emplace_back(F, s);
                std::push_heap(heap.begin(), heap.end());
            }
        };
        // A folded source never reaches descendFactor (folded_gather.h).
        path.forEach(L, [&](std::uint32_t l) { offer(L.source[l]); });
        while (!heap.empty()) {
            std::pop_heap(heap.begin(), heap.end());
            const int s = heap.back().second;
            heap.pop_back();
            if (std::find(opened.begin(), opened.end(), s) != opened.end()) continue;
            if (opened.size() >= std::size_t(maxOpenedClusters)) {
                allOpen = false;
                break;
            }
            opened.push_back(s);
            for (int c = t.firstChild(s); c < t.firstChild(s) + t.childCount(s); ++c) offer(c);
        }
        std::sort(opened.begin(), opened.end());
    }
    // `given`: the point factor to s where linkFactors holds it, else NaN.
    auto collect = [&](auto&& self, int s, std::uint32_t l, bool full, double given) -> void {
        const bool cluster = t.kind(s) == ElementTree::Kind::Cluster;
        double F = 0.0;
        Vec3 w(0.0);
        if (cluster) {
            F = clusterPointFactor(s, w);
            if (!(F > 0.0)) return;
        } else {
            if (!std::isnan(given)) {
                F = given;
            } else {
                t.polygon(s, poly);
                const Vec3 sn = st.frame(s).n;
                // One-sided: core's SIMD kernel (no atan2), or the far
                // field as gatherFactors takes it; two-sided: the
                // reference form, which takes either side.
                const double far = st.opts.farFieldTolerance;
                if (st.isTwoSided(s))
                    F = pointPolygonFormFactor(x, n, poly, sn, true);
                else if (farFieldMayApply(poly, &x, 1, far))
                    formFactorsWithFarField(LambertSource(poly, sn), FarFieldSource(poly, sn),
                                            far, &x, 1, n, &F);
                else
                    F = lambertFormFactor(LambertSource(poly, sn), x, n);
            }
        }
        if (!(F > 0.0)) return;
        if (!t.isLeaf(s) && F > descendFactor &&
            (!cluster || allOpen || std::binary_search(opened.begin(), opened.end(), s))) {
            for (int c = t.firstChild(s); c < t.firstChild(s) + t.childCount(s); ++c)
                self(self, c, l, full, kNaN);
            return;
        }
        const Color b = sourceValue(s);
        if (maxComponent(b) <= 0.0) return;
        sources.push_back({s, l, full, cluster, F, w, b});
    };
    Color foldedH(0.0);
    if (folded)
        for (int e = leaf; e >= 0; e = t.parent(e))
            if (folded->hasField(e)) {
                foldedH += folded->at(e, x);
                if (counts) counts->fieldsRead += 1;
            }
    if (counts) {
        counts->linksAtLeaf += path.atLeaf;
        counts->linksAtAncestors += path.total - path.atLeaf;
        counts->linksFolded += path.total - path.evaluated;
    }
    std::size_t visited = 0;
    path.forEach(L, [&](std::uint32_t l) {
        collect(collect, L.source[l], l, L.visibility[l] == std::uint8_t(LinkVisibility::Full),
                visited < linkFactors.size() ? linkFactors[visited] : kNaN);
        ++visited;
    });
    HRAD_ASSERT(linkFactors.empty() || linkFactors.size() == visited,
                "{} link factors for {} links", linkFactors.size(), visited);
    // Of the partly visible sources, clusters and the elements reached
    // through a cluster link included, only the brightest by unoccluded
    // contribution cast rays: at most `maxSampled` of them (ties broken by
    // their order), and no more than carry `sampledShare` of their light.
    // The others take their link's visible fraction (linkVisibleFraction).
    std::vector<std::uint8_t> cast(sources.size(), 1);
    if (sampledShare < 1.0 || maxSampled > 0) {
        std::vector<std::pair<double, std::uint32_t>> weight;
        double total = 0.0;
        for (std::size_t j = 0; j < sources.size(); ++j) {
            const Source& c = sources[j];
            if (c.full) continue;
            cast[j] = 0;
            weight.push_back({c.F * luminance(c.b), std::uint32_t(j)});
            total += weight.back().first;
        }
        // Brighter first; among equals, the earlier source.
        auto before = [](const auto& a, const auto& b) {
            return a.first != b.first ? a.first > b.first : a.second < b.second;
        };
        if (sampledShare < 1.0) {
            std::sort(weight.begin(), weight.end(), before);
            double covered = 0.0;
            for (std::size_t j = 0; j < weight.size(); ++j) {
                if (covered >= sampledShare * total ||
                    (maxSampled > 0 && j >= std::size_t(maxSampled)))
                    break;
                covered += weight[j].first;
                cast[weight[j].second] = 1;
            }
        } else {
            // The maxSampled brightest, without sorting them all.
            const std::size_t k = std::min(weight.size(), std::size_t(maxSampled));
            if (k < weight.size())
                std::nth_element(weight.begin(), weight.begin() + std::ptrdiff_t(k), weight.end(),
                                 before);
            for (std::size_t j = 0; j < k; ++j) cast[weight[j].second] = 1;
        }
    }
    std::uint32_t fractionLink = ~0u;
    double fraction = -1.0;  // visible fraction of fractionLink; < 0 unknown
    HRAD_ASSERT(linkFractions.empty() || linkFractions.size() == L.size(),
                "{} link fractions for {} links", linkFractions.size(), L.size());
    std::vector<Vec3> rpoly;
    auto linkFraction = [&](std::uint32_t l) {
        if (!linkFractions.empty()) return linkFractions[l];
        if (l == fractionLink) return fraction;
        fractionLink = l;
        return fraction = linkVisibleFraction(st, l, poly, rpoly);
    };
    for (std::size_t j = 0; j < sources.size(); ++j) {
        const Source& c = sources[j];
        const int s = c.s;
        double visible = 1.0;
        if (counts) {
            const bool byFraction = !c.full && !cast[j];
            (c.full ? counts->sourcesFull
                    : byFraction ? counts->sourcesFraction : counts->sourcesRays) += 1;
            if (c.cluster)
                (c.full ? counts->clustersFull
                        : byFraction ? counts->clustersFraction : counts->clustersRays) += 1;
            if (maxComponent(st.emission(s)) > 0.0) counts->emitterSources += 1;
        }
        if (!c.full && !cast[j]) {
            // A fraction the link does not know (its receiver sees the
            // source edge-on from every point tried): half, the midpoint of
            // a partly visible link's range.
            const double v = linkFraction(c.link);
            visible = v >= 0.0 ? v : 0.5;
        } else if (!c.full && c.cluster) {
            Rng rng(hashSeed(seed, std::uint64_t(s)));
            ClusterScratch sc;
            sampleNode(st, s, -c.w, std::max(shadowRays, 1), rng, sc, 0);
            q.clear();
            for (std::size_t i = 0; i < sc.pts[0].size(); ++i)
                q.push_back({x, sc.pts[0][i], patch, sc.pid[0][i]});
            blocked.assign(q.size(), 0);
            st.vis.occluded(q, blocked);
            rays += q.size();
            int open = 0;
            for (const std::uint8_t bl : blocked) open += bl ? 0 : 1;
            visible = q.empty() ? 0.0 : double(open) / double(q.size());
        } else if (!c.full) {
            t.polygon(s, poly);
            const PolygonSampler sampler(poly);
            Rng rng(hashSeed(seed, std::uint64_t(s)));
            stratifiedPoints(sampler, std::max(shadowRays, 1), rng, pts);
            q.clear();
            for (const Vec3& y : pts) q.push_back({x, y, patch, t.patch(s)});
            blocked.assign(q.size(), 0);
            st.vis.occluded(q, blocked);
            rays += q.size();
            visible = kernelWeightedVisibleFraction(q, blocked, n, st.frame(s).n, st.isTwoSided(s));
        }
        h += (c.F * visible) * c.b;
        // What the source's mean misses where its radiosity varies, from
        // the first moments of the solve's B (source_moments.h).
        if (c.full && !c.cluster) {
            // With `sourceB`, the solve's moments scaled to the source's
            // mean here: c.b over the same value of the solve.
            Color scale(1.0);
            if (!sourceB.empty()) {
                const Color ref = reflectedOnly ? st.B[s] - st.emission(s) : st.B[s];
                for (int k = 0; k < 3; ++k)
                    scale[k] = ref[k] > 0.0 ? std::max(c.b[k], 0.0) / ref[k] : 0.0;
            }
            h += sourceMomentIrradiance(st, s, x, n, st.frame(s).n, c.F, scale);
        }
    }
    if (folded) h += foldedH;
    // Links received by the clusters above the patch reach x as they reach
    // the patch in the solve (HierarchyState::clusterIrradiance): by the
    // patch's projected area toward each source.
    for (int a = t.clusterOf(patch); a >= 0; a = t.parent(a)) {
        if (counts) counts->linksAtClustersAbove += L.offset[a + 1] - L.offset[a];
        for (std::uint32_t l = L.offset[a]; l < L.offset[a + 1]; ++l) {
            const int s = L.source[l];
            const Vec3 w = glm::normalize(t.centroid(s) - t.centroid(a));
            const double k =
                double(L.formFactor[l]) * double(st.clusterShare[l]) * patchCosine(st, patch, w);
            if (k > 0.0) h += k * sourceValue(s);
        }
    }
    return h;
}

std::vector<double> HierarchicalSolver::gatherFactors(int patch, std::span<const Vec3> xs,
                                                      std::vector<std::size_t>& row,
                                                      const FoldedGather* folded) const {
    const HierarchyState& st = *s_;
    const ElementTree& t = st.tree;
    const LinkSet& L = st.links;
    const Vec3 n = st.scene.patches[patch].normal();
    // Every (links, point) pair of the points' paths (PathLinks): the
    // links of an element below the deepest field (key e), or a field's
    // unfolded ones above it (key size + field), with where they start in
    // the point's row.
    struct Use {
        std::int64_t key;
        std::uint32_t point;
        std::size_t at;
    };
    std::vector<Use> uses;
    row.assign(xs.size() + 1, 0);
    for (std::size_t i = 0; i < xs.size(); ++i) {
        std::size_t k = row[i];
        const PathLinks path(st, folded, t.locate(patch, xs[i]));
        for (const int e : path.below) {
            uses.push_back({e, std::uint32_t(i), k});
            k += L.offset[e + 1] - L.offset[e];
        }
        if (!path.above.empty()) {
            uses.push_back({std::int64_t(t.size()) + path.field, std::uint32_t(i), k});
            k += path.above.size();
        }
        row[i + 1] = k;
    }
    std::vector<double> F(row.back(), kNaN);
    std::sort(uses.begin(), uses.end(), [](const Use& a, const Use& b) {
        return a.key != b.key ? a.key < b.key : a.point < b.point;
    });
    std::vector<Vec3> poly, pts;
    std::vector<double> out;
    std::vector<std::uint32_t> own;
    const double far = st.opts.farFieldTolerance;
    for (std::size_t u = 0; u < uses.size();) {
        std::size_t v = u;
        pts.clear();
        for (; v < uses.size() && uses[v].key == uses[u].key; ++v) pts.push_back(xs[uses[v].point]);
        std::span<const std::uint32_t> links;
        if (uses[u].key < std::int64_t(t.size())) {
            const int e = int(uses[u].key);
            own.clear();
            for (std::uint32_t l = L.offset[e]; l < L.offset[e + 1]; ++l) own.push_back(l);
            links = own;
        } else {
            links = folded->unfoldedAbove(int(uses[u].key - std::int64_t(t.size())));
        }
        out.resize(pts.size());
        for (std::size_t j = 0; j < links.size(); ++j) {
            const int s = L.source[links[j]];
            // Clusters and two-sided sources: gatherAt's own forms.
            if (t.kind(s) == ElementTree::Kind::Cluster || st.isTwoSided(s)) continue;
            t.polygon(s, poly);
            // A small distant source: the far-field form where its bound is
            // within the tolerance (far_field.h), Lambert's formula elsewhere.
            const Vec3 sn = st.frame(s).n;
            const std::size_t m = pts.size();
            if (farFieldMayApply(poly, pts.data(), m, far))
                formFactorsWithFarField(LambertSource(poly, sn), FarFieldSource(poly, sn), far,
                                        pts.data(), m, n, out.data());
            else
                lambertFormFactors(LambertSource(poly, sn), pts.data(), m, n, out.data());
            for (std::size_t q = 0; q < m; ++q) F[uses[u + q].at + j] = out[q];
        }
        u = v;
    }
    return F;
}

std::unique_ptr<FoldedGather> HierarchicalSolver::foldedGather(
    bool reflectedOnly, std::span<const Color> sourceB, std::span<const double> linkFractions,
    double descendFactor, bool foldPartial, const GatherFoldOptions& opts) const {
    std::unique_ptr<FoldedGather> out;
    s_->arena.execute([&] {
        out = std::make_unique<FoldedGather>(*s_, reflectedOnly, sourceB, linkFractions,
                                             descendFactor, foldPartial, opts);
    });
    return out;
}

std::vector<double> HierarchicalSolver::linkVisibleFractions() const {
    const HierarchyState& st = *s_;
    const LinkSet& L = st.links;
    std::vector<double> out(L.size(), -1.0);
    s_->arena.execute([&] {
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, L.size(), 1024), [&](const auto& r) {
            std::vector<Vec3> poly, rpoly;
            for (std::size_t l = r.begin(); l != r.end(); ++l)
                out[l] = linkVisibleFraction(st, std::uint32_t(l), poly, rpoly);
        });
    });
    return out;
}

MeshSolution HierarchicalSolver::meshSolution() const {
    MeshSolution m = s_->leafSolution(true);
    const HierarchyState& st = *s_;
    if (!st.opts.finalGather) return m;
    // Final gather at the leaves' centroids, in leafSolution()'s order
    // (ascending leaf ids); each leaf's rays are seeded by its key. A second
    // pass gathers from the first pass's values (pulled up the trees, area
    // weighted), so that sources next to creases, where the pushed-down
    // values are least accurate, are corrected too.
    const auto t0 = Clock::now();
    const ElementTree& t = st.tree;
    const std::vector<int> leaves = t.leaves();
    std::vector<std::uint64_t> rays(leaves.size(), 0);
    std::vector<Color> source;  // empty: the solve's B
    for (int pass = 0; pass < 2; ++pass) {
        ProgressReporter report(st.opts.progress, fmt::format("final gather ({} of 2)", pass + 1),
                                leaves.size(), "leaves");
        s_->arena.execute([&] {
            tbb::parallel_for(
                tbb::blocked_range<std::size_t>(0, leaves.size(), 32), [&](const auto& r) {
                    for (std::size_t i = r.begin(); i != r.end(); ++i) {
                        const int e = leaves[i], p = t.patch(e);
                        if (st.isHidden(e)) {
                            m.radiosity[i] = st.B[e];
                            continue;
                        }
                        std::uint64_t n = 0;
                        const Color h = gatherAt(p, t.centroid(e), false, st.opts.finalGatherRays,
                                                 hashSeed(t.key(e), 0x6667ULL), n, 0.02, source);
                        rays[i] += n;
                        m.radiosity[i] = st.emission(e) + st.reflectance(e) * h;
                    }
                    report.advance(r.size());
                });
        });
        report.finish();
        if (pass == 1) break;
        source = pulledUp(t, leaves, m.radiosity, st.exposedArea);
    }
    // The vertex values keep the linear push's shape about each leaf, moved
    // by the final gather's correction of the leaf's mean (area weighted at
    // shared vertices), so they no longer keep the solve's darker means.
    std::vector<Color> shift(m.vertices.size(), Color(0.0));
    std::vector<double> weight(m.vertices.size(), 0.0);
    for (std::size_t i = 0; i < leaves.size(); ++i)
        for (std::uint32_t k = m.cornerOffset[i]; k < m.cornerOffset[i + 1]; ++k) {
            if (st.isHidden(leaves[i])) break;
            shift[m.corners[k]] += t.area(leaves[i]) * (m.radiosity[i] - st.B[leaves[i]]);
            weight[m.corners[k]] += t.area(leaves[i]);
        }
    for (std::size_t v = 0; v < shift.size(); ++v)
        if (weight[v] > 0.0)
            m.vertexRadiosity[v] =
                glm::max(m.vertexRadiosity[v] + shift[v] / weight[v], Color(0.0));
    std::uint64_t total = 0;
    for (const std::uint64_t r : rays) total += r;
    m.stats["final_gather"] = {
        {"leaves", leaves.size()},
        {"rays", total},
        {"seconds", std::chrono::duration<double>(Clock::now() - t0).count()}};
    return m;
}
PolyData HierarchicalSolver::linksPolyData() const {
    PolyData pd;
    s_->arena.execute([&] { pd = s_->linksPolyData(); });
    return pd;
}

LagrangeMesh HierarchicalSolver::lagrangeMesh(int depth) const {
    return s_->lagrangeMesh(depth);
}

CouplingResidual HierarchicalSolver::couplingResidual(std::uint32_t link, int receiverRule,
                                                      int sourceCells) const {
    return s_->couplingResidual(link, receiverRule, sourceCells);
}

std::vector<LagrangeMesh> HierarchicalSolver::coarserLagrangeMeshes() const {
    std::vector<LagrangeMesh> cuts;
    if (s_->opts.basis == ElementBasis::Constant) return cuts;
    int deepest = 0;
    for (int e : s_->tree.leaves()) deepest = std::max(deepest, s_->tree.level(e));
    for (int d = 0; d < deepest; ++d) cuts.push_back(s_->lagrangeMesh(d));
    return cuts;
}

PolyData HierarchicalSolver::clustersPolyData() const {
    return s_->clustersPolyData();
}
nlohmann::json HierarchicalSolver::stats() const {
    return s_->statsJson();
}

}  // namespace hrad::hierarchy
