// Link refinement (Hanrahan, Salzman and Aupperle 1991, sec. 3) of
// interactions {p, q} (links both ways) as rounds over a flat list: every
// round evaluates its interactions in parallel (each a pure function of its
// element pair and the current solution), then splits the chosen elements
// serially in id order and replaces the split interactions by their
// children. Element ids, link order and every random number are therefore the
// same for any thread count.
#include <hrad/core/error.h>
#include <hrad/core/form_factor.h>
#include <hrad/core/log.h>
#include <hrad/core/sampling.h>
#include <hrad/core/segment_distance.h>
#include <hrad/core/weighted_visibility.h>
#include <hrad/hierarchy/element_form_factor.h>
#include <hrad/hierarchy/hierarchy_state.h>
#include <hrad/hierarchy/kernel_bounds.h>

#include "bases/bases.h"
#include "cluster_links.h"
#include "exposed_sampling.h"
#include "oracles/oracles.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <chrono>
#include <numeric>
#include <type_traits>

namespace hrad::hierarchy {

namespace {

using Clock = std::chrono::steady_clock;

double seconds(Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double>(b - a).count();
}

/// The fitted gradient g of a link's point factor over an element (polygon
/// `poly`, centroid c), scaled where the linear factor F + g . (x - c) would
/// fall below -F at a corner of the element (a slope limiter in the manner
/// of Barth and Jespersen 1989). The least-squares plane through five
/// samples of a factor that varies far from linearly (thin elements along a
/// contact edge) can fall far below zero there; the linear push then sends
/// negative irradiance to one child and too much to the other, and the
/// moments this leaves on the receiver come back through the sources'
/// gradients with a gain above one: office2.mgf (issue 13) diverged in its
/// first pass, residual 1e228 after 1,000 sweeps. A bound of -F and not 0:
/// holding the linear factor non-negative moved the Cornell box's
/// hierarchical-dm bias from -0.18% to -0.20%; at -F it is -0.17%.
Vec3 limitSlope(Vec3 g, std::span<const Vec3> poly, Vec3 c, double F) {
    double reach = 0.0;
    for (const Vec3& v : poly) reach = std::max(reach, -glm::dot(g, v - c));
    const double cap = 2.0 * std::max(F, 0.0);
    return reach > cap ? g * (cap / reach) : g;
}

/// The deepest adaptive quadrature of an accepted link whose estimate
/// exceeds its tolerance at the depth the options ask for. Along a contact
/// edge the cells at depth d number 2^d, so a deeper rule costs that much
/// more, on a few links: 751 of the Cornell box's 111k evaluated, 33 of them
/// still over it at 12 levels.
constexpr int kMaxQuadratureDepth = 12;

struct Scratch {
    std::vector<Vec3> R, S;
    Shaft shaft;
    std::vector<Vec3> pr, ps, piece;
    std::vector<double> cdf;
    std::vector<int> perm;
    std::vector<SegmentQuery> queries;
    std::vector<std::uint8_t> blocked;
    ClusterScratch cluster;
    double embreeSeconds = 0.0, evalSeconds = 0.0;
    std::uint64_t shaftTests = 0, shaftCulled = 0, evaluations = 0;
    std::uint64_t quadratureDeepened = 0, quadratureRefined = 0, quadratureKept = 0;
};

/// n stratified, jittered points on convex polygon `poly`: a k x m grid on
/// the unit square mapped by area-weighted fan triangles (as stratifiedPoints
/// in core, without its allocations).
void stratified(std::span<const Vec3> poly, int n, Rng& rng, std::vector<double>& cdf,
                std::vector<Vec3>& out) {
    fanCdf(poly, cdf);
    int k = int(std::sqrt(double(n)));
    while (n % k) --k;
    const int m = n / k;
    out.clear();
    for (int i = 0; i < k; ++i)
        for (int j = 0; j < m; ++j) {
            const double u1 = (i + rng.uniform()) / k, u2 = (j + rng.uniform()) / m;
            out.push_back(fanPoint(poly, cdf, u1, u2));
        }
}

/// The point of convex polygon `p` (unit normal n) nearest to `q`.
Vec3 nearestPoint(std::span<const Vec3> p, Vec3 n, Vec3 q) {
    const Vec3 x = q - glm::dot(q - p[0], n) * n;
    bool inside = true;
    for (std::size_t i = 0; i < p.size(); ++i)
        if (glm::dot(glm::cross(p[(i + 1) % p.size()] - p[i], x - p[i]), n) < 0.0) inside = false;
    if (inside) return x;
    Vec3 best = p[0];
    double bd = kInf;
    for (std::size_t i = 0; i < p.size(); ++i) {
        const Vec3 y = closestPointOnSegment(x, p[i], p[(i + 1) % p.size()]);
        const double d = glm::dot(y - x, y - x);
        if (d < bd) {
            bd = d;
            best = y;
        }
    }
    return best;
}

/// Evaluates interactions for oracle O in basis Basis: geometry, ranges and
/// visibility in stages, asking O after each whether the link must be
/// refined; an accepted link gets its coupling from the basis.
template <class O, class Basis>
struct Evaluator {
    const HierarchyState& st;
    Scratch& sc;

    /// Shadow-ray visibility of the pair: the visible fraction of the
    /// unoccluded factor `Fpq` (q of area `Aq` to p), its class and whether
    /// the shaft proved it unoccluded. `inheritedEmpty`: an ancestor pair's
    /// shaft, which holds this pair's, was found empty (it counts as a
    /// culled shaft test).
    double visibility(int p, int q, Vec3 np, Vec3 nq, double Fpq, double Aq, std::uint8_t& cls,
                      std::uint32_t& nrays, bool inheritedEmpty, bool& shaftEmpty) {
        const int pp = st.tree.patch(p), pq = st.tree.patch(q);
        shaftEmpty = false;
        if (st.opts.shaftCulling || st.opts.bounds == BoundVariant::Conservative) {
            ++sc.shaftTests;
            if (inheritedEmpty) {
                shaftEmpty = true;
            } else {
                buildShaft(sc.R, sc.S, st.shaftBuildTol, sc.shaft);
                shaftEmpty = !st.bvh.mayBlock(sc.shaft, pp, pq);
            }
            if (shaftEmpty) ++sc.shaftCulled;
        }
        // An end that holds hidden area (HierarchyState::exposedArea) sends
        // and receives by its exposed part alone: the rays sample that part,
        // and its exact share of the area scales the fraction they find. The
        // link is then never fully visible (a point of the receiver does not
        // see the hidden part of the source).
        const double exposed = st.exposedFraction(p) * st.exposedFraction(q);
        if ((shaftEmpty && st.opts.shaftCulling) || st.opts.shadowRays <= 0) {
            cls = std::uint8_t(exposed < 1.0 ? LinkVisibility::Partial : LinkVisibility::Full);
            return exposed;
        }
        const int n = st.opts.shadowRays;
        Rng rng(hashSeed(st.tree.key(p), st.tree.key(q), st.opts.seed));
        if (st.holdsHidden(p))
            exposedPoints(st, p, n, rng, sc.piece, sc.cdf, sc.pr);
        else
            stratified(sc.R, n, rng, sc.cdf, sc.pr);
        if (st.holdsHidden(q))
            exposedPoints(st, q, n, rng, sc.piece, sc.cdf, sc.ps);
        else
            stratified(sc.S, n, rng, sc.cdf, sc.ps);
        sc.perm.resize(n);
        std::iota(sc.perm.begin(), sc.perm.end(), 0);
        for (int i = n - 1; i > 0; --i) {
            const int j = std::min(int(rng.uniform() * (i + 1)), i);
            std::swap(sc.perm[i], sc.perm[j]);
        }
        sc.queries.resize(n);
        for (int i = 0; i < n; ++i)
            sc.queries[i] = SegmentQuery{sc.pr[i], sc.ps[sc.perm[i]], pp, pq};
        sc.blocked.assign(n, 0);
        const auto t0 = Clock::now();
        st.vis.occluded(sc.queries, sc.blocked);
        sc.embreeSeconds += seconds(t0, Clock::now());
        nrays += std::uint32_t(n);
        int open = 0;
        for (int i = 0; i < n; ++i) open += sc.blocked[i] ? 0 : 1;
        cls = std::uint8_t(open == 0                   ? LinkVisibility::None
                           : open == n && exposed == 1.0 ? LinkVisibility::Full
                                                         : LinkVisibility::Partial);
        if (open == n) return exposed;
        // No ray open. The difference estimator counts the kernel its rays
        // missed as visible: right at a contact, whose near pairs are open
        // where area-uniform rays seldom land, but not between faces a few
        // millimetres apart with a third between them (the Graz office's
        // shelves: F 0.94 with all 16 rays blocked, row sums up to 5). One
        // more ray where the kernel peaks decides: from the receiver's
        // point nearest the source's centroid to the source's point nearest
        // that (each a millionth of the way to its centroid); blocked, the
        // link carries nothing (but keeps its unoccluded upper bound, so
        // that the oracle refines it where that matters, and the final
        // gathers, which cast their own rays, still see it).
        if (open == 0) {
            const Vec3 rc = st.tree.centroid(p), scq = st.tree.centroid(q);
            Vec3 a = nearestPoint(sc.R, np, scq);
            a += 1e-6 * (rc - a);
            Vec3 b = nearestPoint(sc.S, nq, a);
            b += 1e-6 * (scq - b);
            sc.queries.assign(1, SegmentQuery{a, b, pp, pq});
            sc.blocked.assign(1, 0);
            st.vis.occluded(sc.queries, sc.blocked);
            ++nrays;
            if (sc.blocked[0]) return 0.0;
            sc.queries.resize(std::size_t(n));
            for (int i = 0; i < n; ++i)
                sc.queries[std::size_t(i)] = SegmentQuery{sc.pr[i], sc.ps[sc.perm[i]], pp, pq};
            sc.blocked.assign(std::size_t(n), 1);
        }
        // Partly visible: the fraction of the transport, not of the rays, by
        // the difference estimator (weighted_visibility.h). Over exposed
        // parts it takes the unoccluded factor of the whole elements, scaled
        // to theirs by the kernel's mean (the same over the exposed part as
        // over the whole), with q's whole area.
        return exposed * visibleFractionByDifference(sc.queries, sc.blocked, np, nq, Aq, Fpq);
    }

    void operator()(Interaction& c, LinkDecision& d, std::uint32_t& nrays) {
        nrays = 0;
        // An element under a solid resting on its patch neither gathers nor
        // shoots (HierarchyState::hidden).
        // So does one whose leaves are all hidden.
        if (st.isHidden(c.p) || st.isHidden(c.q) || st.exposedFraction(c.p) <= 0.0 ||
            st.exposedFraction(c.q) <= 0.0) {
            d = LinkDecision::Drop;
            return;
        }
        const bool cluster = c.p == c.q || st.tree.kind(c.p) == ElementTree::Kind::Cluster ||
                             st.tree.kind(c.q) == ElementTree::Kind::Cluster;
        if (c.evaluated) {
            d = !O::refineEvaluated(st, c) ? LinkDecision::Accept
                : cluster ? clusterSplit(st, c.p, c.q, st.nodeRadius(c.p), st.nodeRadius(c.q))
                          : st.chooseSplit(c.p, c.q);
            return;
        }
        const auto t0 = Clock::now();
        ++sc.evaluations;
        if (cluster)
            evaluateClusterLink<O>(st, sc.cluster, c, d, nrays, sc.embreeSeconds);
        else
            evaluateNew(c, d, nrays);
        sc.evalSeconds += seconds(t0, Clock::now());
    }

    /// The receiver point of `R` (normal nr, centroid rc) nearest the
    /// source's centroid `sc3`, a millionth of the way to rc: where a small
    /// source next to the middle of an edge makes F peak, between the corner
    /// samples. Its factor widens the base rule's range (sampleRange).
    static Vec3 rangePoint(std::span<const Vec3> R, Vec3 nr, Vec3 rc, Vec3 sc3) {
        const Vec3 x = nearestPoint(R, nr, sc3);
        return x + 1e-6 * (rc - x);
    }
    /// Range of the unoccluded point factor over a receiver, from the base
    /// rule's samples and the factor `f` at its rangePoint.
    static void sampleRange(const ElementFormFactor& base, double f, double& lo, double& hi) {
        lo = std::min(base.lo, f);
        hi = std::max(base.hi, f);
    }

    void evaluateNew(Interaction& c, LinkDecision& d, std::uint32_t& nrays) {
        const ElementTree& t = st.tree;
        const int p = c.p, q = c.q;
        const Frame& PP = st.frame(p);
        const Frame& PQ = st.frame(q);
        // sc.R holds p's polygon and sc.S q's, oriented towards each other.
        t.polygon(p, sc.R);
        t.polygon(q, sc.S);
        Vec3 np = PP.n, nq = PQ.n;
        if (st.isTwoSided(p) && glm::dot(t.centroid(q) - PP.origin, np) < 0.0) {
            np = -np;
            std::reverse(sc.R.begin(), sc.R.end());
        }
        if (st.isTwoSided(q) && glm::dot(t.centroid(p) - PQ.origin, nq) < 0.0) {
            nq = -nq;
            std::reverse(sc.S.begin(), sc.S.end());
        }
        double hq = -kInf, hp = -kInf;
        for (const Vec3& v : sc.S) hq = std::max(hq, glm::dot(v - sc.R[0], np));
        for (const Vec3& v : sc.R) hp = std::max(hp, glm::dot(v - sc.S[0], nq));
        c.evaluated = 1;
        const double ftol = 1e-9 * st.diameter;
        if (hq <= ftol || hp <= ftol) {
            d = LinkDecision::Drop;
            return;
        }
        const HierarchicalOptions& o = st.opts;
        // The far-field form of Lambert's factor in the quadrature: within
        // a tenth of the quadrature's tolerance, so that the link's error
        // estimate (which counts it) stays within the tolerance it had.
        const double farTol = std::min(o.farFieldTolerance, 0.1 * o.quadratureTolerance);
        LinkContext x{st, p, q, t.area(p), t.area(q), st.gathers(p), st.gathers(q)};
        const double Ap = x.Ap, Aq = x.Aq;
        // Integrate over the smaller side; congruent sides (areas within
        // rounding, as in chooseSplit) take p, whatever the scale.
        const bool overP = Ap <= (1.0 + 1e-9) * Aq;
        // Refine the link if the oracle says so, unless neither side may split.
        auto refine = [&](bool coarse) {
            if (!coarse) return false;
            d = st.chooseSplit(p, q);
            return d != LinkDecision::Accept;
        };

        // Five samples on each side first (corners and centre of a quad):
        // enough for every decision to split, which then costs no rays. The
        // range points ride in the same SIMD batches.
        const Vec3 xp = rangePoint(sc.R, np, t.centroid(p), t.centroid(q));
        const Vec3 xq = rangePoint(sc.S, nq, t.centroid(q), t.centroid(p));
        double fxp = 0.0, fxq = 0.0;
        const ElementFormFactor bp =
            elementFormFactor(sc.R, np, sc.S, nq, 1.0, 0, nullptr, {&xp, 1}, &fxp, farTol);
        const ElementFormFactor bq =
            elementFormFactor(sc.S, nq, sc.R, np, 1.0, 0, nullptr, {&xq, 1}, &fxq, farTol);
        // F_pq estimated from the smaller side, where the rule is better.
        x.Fest = overP ? bp.mean : bq.mean * Aq / Ap;
        if (refine(O::refineOnEstimate(x))) return;
        // Unoccluded ranges over p and over q.
        sampleRange(bp, fxp, x.ploLo, x.ploHi);
        sampleRange(bq, fxq, x.qloLo, x.qloHi);
        if (st.linkRanges && o.bounds == BoundVariant::Conservative) {
            const FormFactorRange rp = conservativeFormFactorRange(sc.R, np, sc.S, nq, Aq);
            const FormFactorRange rq = conservativeFormFactorRange(sc.S, nq, sc.R, np, Ap);
            x.ploLo = std::min(x.ploLo, rp.lo);
            x.ploHi = std::max(x.ploHi, rp.hi);
            x.qloLo = std::min(x.qloLo, rq.lo);
            x.qloHi = std::max(x.qloHi, rq.hi);
        }
        if (!(x.ploHi > 0.0) && !(x.qloHi > 0.0)) {
            d = LinkDecision::Drop;
            return;
        }
        // For the conservative variant the rays only give the transport,
        // never the range.
        if (refine(O::refineBeforeVisibility(x))) return;

        std::uint8_t cls = 0;
        bool shaftEmpty = false;
        x.frac = visibility(p, q, np, nq, x.Fest, Aq, cls, nrays, c.shaftEmpty != 0, shaftEmpty);
        c.shaftEmpty = shaftEmpty ? 1 : 0;
        const double frac = x.frac;
        double& loP = x.loP;
        double& hiP = x.hiP;
        double& loQ = x.loQ;
        double& hiQ = x.hiQ;
        if (st.linkRanges) {
            const bool full = cls == std::uint8_t(LinkVisibility::Full);
            if (o.bounds == BoundVariant::Estimated) {
                // Rays that all end blocked do not prove the pair occluded:
                // a small opening between them (the mouth of a shelf, a hole
                // in a plate) is missed by 16 rays at a coarse level, and an
                // upper bound of 0 there made the oracle accept the link and
                // drop it, light and all. Partly occluded or occluded, the
                // kernel keeps its unoccluded upper bound, as in the
                // conservative variant below; the oracle refines the pair
                // while that bound matters (test_sampled_occlusion.cpp: with
                // a bound of 0, 0.37 of the light through a small hole
                // reached the floor).
                loP = full ? x.ploLo : 0.0;
                hiP = x.ploHi;
                loQ = full ? x.qloLo : 0.0;
                hiQ = x.qloHi;
            } else {
                loP = shaftEmpty ? x.ploLo : 0.0;
                hiP = x.ploHi;
                loQ = shaftEmpty ? x.qloLo : 0.0;
                hiQ = x.qloHi;
            }
            // A point of either end need not see the hidden part of the other.
            if (st.holdsHidden(p) || st.holdsHidden(q)) loP = loQ = 0.0;
        }
        if (refine(O::refineAfterVisibility(x))) return;
        // Accepted: the transported form factor, adaptively, integrated over
        // the smaller element (the kernel is smoother over it).
        double F = 0.0;
        if (frac > 0.0) {
            auto quadrature = [&](int depth) {
                return overP ? elementFormFactor(sc.R, np, sc.S, nq, o.quadratureTolerance, depth,
                                                 &bp, {}, nullptr, farTol)
                             : elementFormFactor(sc.S, nq, sc.R, np, o.quadratureTolerance, depth,
                                                 &bq, {}, nullptr, farTol);
            };
            ElementFormFactor r = quadrature(o.quadratureDepth);
            // The allowance: the tolerance relative to the link's own F.
            // Where the depth stopped the splitting before the estimate met
            // it (a contact, where the kernel is singular along the shared
            // edge), the error can be a tenth of F (patch 13 to 0 of the
            // Cornell box): integrate deeper. A link still over it there is
            // refined only where the unmet error matters at the oracle's
            // tolerance (unmetMatters); a link that neither may refine keeps
            // its estimate. Along a contact the kernel's singularity looks
            // the same at every scale, so the children of such a link are
            // over again: on the furnished room, refining every one of them
            // cost 1.3x the CPU of the whole hierarchical solve, and no
            // link of it or of the Cornell box carried an unmet error that
            // the oracle would refine for.
            auto over = [&](const ElementFormFactor& f) {
                return f.unmetError > o.quadratureTolerance * f.mean;
            };
            // Would the oracle refine a link that carried no more than the
            // unmet error (at the link's visible fraction)? Then that error
            // matters at the oracle's tolerance and the link is refined;
            // else it keeps its estimate.
            auto unmetMatters = [&](const ElementFormFactor& f) {
                const double u = overP ? f.unmetError : f.unmetError * Aq / Ap;  // F_pq units
                LinkContext y = x;
                y.Fest = u;
                y.ploLo = y.qloLo = y.loP = y.loQ = 0.0;
                y.ploHi = u;
                y.qloHi = u * Ap / Aq;
                y.hiP = u * frac;
                y.hiQ = u * frac * Ap / Aq;
                return O::refineOnEstimate(y) || O::refineBeforeVisibility(y) ||
                       O::refineAfterVisibility(y);
            };
            if (over(r) && o.quadratureDepth > 0) {
                ++sc.quadratureDeepened;
                const int deepest = std::max(kMaxQuadratureDepth, o.quadratureDepth);
                for (int depth = o.quadratureDepth + 2; over(r) && depth <= deepest; depth += 2)
                    r = quadrature(depth);
                if (over(r)) {
                    if (!unmetMatters(r)) {
                        ++sc.quadratureKept;
                    } else {
                        ++sc.quadratureRefined;
                        if (refine(true)) return;
                    }
                }
            }
            F = overP ? r.mean : r.mean * Aq / Ap;
            F *= frac;
        }
        const double Fqp = F * Ap / Aq;
        // The ranges are of the factor at points of each end's exposed part,
        // whose mean is F scaled to that part (HierarchyState::exposedScale);
        // they hold F too.
        const double sp = st.exposedScale(p), sq = st.exposedScale(q);
        if (st.linkRanges) {
            loP = std::min(loP, F);
            hiP = std::max(hiP, F * sp);
            loQ = std::min(loQ, Fqp);
            hiQ = std::max(hiQ, Fqp * sq);
        } else {
            loP = hiP = F * sp;
            loQ = hiQ = Fqp * sq;
        }
        if (!(hiP > 0.0) && !(hiQ > 0.0)) {
            d = LinkDecision::Drop;
            return;
        }
        c.F = float(F);
        c.loP = float(loP);
        c.hiP = float(hiP);
        c.loQ = float(loQ);
        c.hiQ = float(hiQ);
        c.vis = cls;
        if constexpr (O::kJudgesCoupling && std::is_same_v<Basis, GalerkinBasis>) {
            float e[4];
            GalerkinBasis::couplingErrors(st, c, e, &O::decidedByOneSide);
            c.gPu = e[0];
            c.gPv = e[1];
            c.gQu = e[2];
            c.gQv = e[3];
            if (refine(O::refineOnCoupling(st, c))) return;
        }
        Basis::couple(c, LinkGeometry{limitSlope(bp.gradient, sc.R, t.centroid(p), F),
                                      limitSlope(bq.gradient, sc.S, t.centroid(q), Fqp), PP, PQ});
        d = LinkDecision::Accept;
    }
};

/// Patches r and s face each other: some part of each lies in front of the
/// other (either side of a two-sided one).
bool patchesFace(const HierarchyState& st, int r, int s, double tol) {
    const Patch& a = st.scene.patches[r];
    const Patch& b = st.scene.patches[s];
    auto front = [&](const Patch& recv, bool two, const Patch& other) {
        for (const Vec3& v : other.vertices) {
            const double h = recv.frame.height(v);
            if (h > tol || (two && h < -tol)) return true;
        }
        return false;
    };
    return front(a, st.twoSided[r], b) && front(b, st.twoSided[s], a);
}

}  // namespace

LinkDecision HierarchyState::chooseSplit(int p, int q) const {
    const bool cp = canSplit(p), cq = canSplit(q);
    if (!cp && !cq) return LinkDecision::Accept;
    // Congruent elements (the halves of a symmetric room, siblings) have
    // areas that differ by rounding alone, and differently at every scale
    // of the input: within 1e-9 of each other they count as equal and p is
    // split, so that rounding never decides which side refines.
    if (cp && cq)
        return tree.area(p) >= (1.0 - 1e-9) * tree.area(q) ? LinkDecision::SplitP
                                                           : LinkDecision::SplitQ;
    return cp ? LinkDecision::SplitP : LinkDecision::SplitQ;
}

std::vector<Interaction> HierarchyState::initialCandidatePairs() const {
    // Every pair {p, q}, p < q, of facing patches of which one gathers. The
    // patches in front of p's plane are found in the patch BVH (a box wholly
    // behind or on the plane holds none), so the work follows the number of
    // candidates rather than the number of pairs: a flat grid of n quads
    // under a lamp costs O(n log n), not n^2 / 2 tests. Each p's candidates
    // are sorted by q and the lists joined in p order, the order of the
    // plain double loop, for any thread count.
    const int np = tree.patchCount();
    const double tol = 1e-9 * diameter;
    const double boxTol = 0.5 * tol;  // boxes conservatively: rounding of the box centre
    std::vector<std::vector<int>> front(static_cast<std::size_t>(np));
    std::atomic<std::size_t> total{0};
    std::atomic<bool> tooMany{false};
    ProgressReporter report(opts.progress, "initial linking", std::uint64_t(np), "patches");
    tbb::parallel_for(tbb::blocked_range<int>(0, np, 64), [&](const tbb::blocked_range<int>& r) {
        for (int p = r.begin(); p != r.end() && !tooMany.load(std::memory_order_relaxed); ++p) {
            const Frame& f = scene.patches[p].frame;
            const bool two = twoSided[p] != 0;
            const bool pg = gathers(tree.root(p));
            std::vector<int>& out = front[std::size_t(p)];
            bvh.query(
                [&](const Bounds3& b) {
                    const double h = f.height(b.center());
                    const double reach = glm::dot(glm::abs(f.n), 0.5 * (b.hi - b.lo));
                    return h + reach > boxTol || (two && h - reach < -boxTol);
                },
                [&](int q) {
                    if (q <= p || (!pg && !gathers(tree.root(q)))) return;
                    if (patchesFace(*this, p, q, tol)) out.push_back(q);
                });
            std::sort(out.begin(), out.end());
            if (total.fetch_add(out.size(), std::memory_order_relaxed) + out.size() >
                opts.maxInitialLinks)
                tooMany.store(true, std::memory_order_relaxed);
        }
        report.advance(std::uint64_t(r.size()));
    });
    if (tooMany.load())
        throw Error(fmt::format(
            "hierarchical radiosity: more than {} candidate initial links (pairs of facing "
            "patches) among {} patches; the refinement is quadratic in the facing pairs. "
            "Merge small patches, or raise the limit (--max-initial-links)",
            opts.maxInitialLinks, np));
    std::vector<Interaction> pairs0;
    pairs0.reserve(total.load());
    for (int p = 0; p < np; ++p)
        for (int q : front[std::size_t(p)]) {
            Interaction c;
            c.p = tree.root(p);
            c.q = tree.root(q);
            pairs0.push_back(c);
        }
    return pairs0;
}

void HierarchyState::expandLinks(std::vector<Interaction>&& accepted) {
    // Fixed chunks of pairs, each expanded into a link set of its own in
    // parallel and the sets joined in chunk order: the links of the serial
    // loop, in its order, for any thread count.
    constexpr std::size_t kChunk = 4096;
    const std::size_t chunks = (accepted.size() + kChunk - 1) / kChunk;
    std::vector<LinkSet> parts(chunks);
    // The stored pairs, with their links' indices before the sort (within
    // their chunk's set until the sets are joined).
    std::vector<StoredInteraction> stored(accepted.size());
    std::vector<float> errors;
    if (opts.oracle == Oracle::Coefficient) errors.resize(4 * accepted.size());
    withBasis(opts, [&](auto basis) {
        using Basis = decltype(basis);
        CouplingBlocks blocks;
        Basis::couplePairs(*this, accepted, blocks);
        tbb::parallel_for(std::size_t(0), chunks, [&](std::size_t k) {
            const std::size_t i0 = k * kChunk, i1 = std::min(accepted.size(), i0 + kChunk);
            LinkSet& L = parts[k];
            L.couplingSize = links.couplingSize;
            std::size_t n = 0;
            for (std::size_t i = i0; i < i1; ++i)
                n += std::size_t(gathers(accepted[i].p)) + std::size_t(gathers(accepted[i].q));
            L.reserve(n);
            for (std::size_t i = i0; i < i1; ++i) {
                const Interaction& c = accepted[i];
                const double apq = tree.area(c.p) / tree.area(c.q);
                const std::span<const float> b = blocks.of(i);
                StoredInteraction& s = stored[i];
                s.p = c.p;
                s.q = c.q;
                s.vis = c.vis;
                s.shaftEmpty = c.shaftEmpty;
                s.toP = std::bit_cast<std::uint32_t>(c.F);
                // A pair kept from an earlier pass has its links already, made
                // by the same expansion of the same pair.
                if (gathers(c.p)) {
                    s.toP = std::uint32_t(L.size());
                    if (c.linkP != Interaction::kNoLink)
                        L.pushCopy(links, c.linkP);
                    else
                        Basis::expand(L, c, true, apq, b);
                }
                if (gathers(c.q)) {
                    s.toQ = std::uint32_t(L.size());
                    if (c.linkQ != Interaction::kNoLink)
                        L.pushCopy(links, c.linkQ);
                    else
                        Basis::expand(L, c, false, apq, b);
                }
                if (opts.oracle == Oracle::Coefficient)
                    std::copy_n(std::array<float, 4>{c.gPu, c.gPv, c.gQu, c.gQv}.begin(), 4,
                                errors.begin() + std::ptrdiff_t(4 * i));
            }
        });
        couplingCache.store(accepted, std::move(blocks));
    });
    std::vector<Interaction>().swap(accepted);
    std::vector<std::size_t> base(chunks + 1, 0);
    for (std::size_t k = 0; k < chunks; ++k) base[k + 1] = base[k] + parts[k].size();
    LinkSet L;
    L.couplingSize = links.couplingSize;
    L.resize(base[chunks]);
    tbb::parallel_for(std::size_t(0), chunks, [&](std::size_t k) {
        L.assign(base[k], parts[k]);
        LinkSet().swap(parts[k]);
        const std::size_t i0 = k * kChunk, i1 = std::min(stored.size(), i0 + kChunk);
        for (std::size_t i = i0; i < i1; ++i) {
            StoredInteraction& s = stored[i];
            if (gathers(s.p)) s.toP += std::uint32_t(base[k]);
            if (gathers(s.q)) s.toQ += std::uint32_t(base[k]);
        }
    });
    links = LinkSet{};
    std::vector<std::uint32_t> position;
    L.sortByReceiver(tree.size(), &position);
    links = std::move(L);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, stored.size(), 4096), [&](const auto& r) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
            StoredInteraction& s = stored[i];
            if (gathers(s.p)) s.toP = position[s.toP];
            if (gathers(s.q)) s.toQ = position[s.toQ];
        }
    });
    pairs = std::move(stored);
    pairErrors = std::move(errors);
}

std::vector<Interaction> HierarchyState::restorePairs() const {
    std::vector<Interaction> out(pairs.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, pairs.size(), 4096),
                      [&](const tbb::blocked_range<std::size_t>& range) {
                          for (std::size_t i = range.begin(); i != range.end(); ++i) {
                              const StoredInteraction& s = pairs[i];
                              Interaction& c = out[i];
                              c.p = s.p;
                              c.q = s.q;
                              c.vis = s.vis;
                              c.shaftEmpty = s.shaftEmpty;
                              c.evaluated = 1;
                              if (!pairErrors.empty()) {
                                  const float* e = pairErrors.data() + 4 * i;
                                  c.gPu = e[0];
                                  c.gPv = e[1];
                                  c.gQu = e[2];
                                  c.gQv = e[3];
                              }
                              if (gathers(c.p)) {
                                  c.linkP = s.toP;
                                  c.F = links.formFactor[s.toP];
                                  c.loP = links.lower[s.toP];
                                  c.hiP = links.upper[s.toP];
                              } else {
                                  c.F = std::bit_cast<float>(s.toP);
                              }
                              if (gathers(c.q)) {
                                  c.linkQ = s.toQ;
                                  c.loQ = links.lower[s.toQ];
                                  c.hiQ = links.upper[s.toQ];
                              }
                          }
                      });
    return out;
}

std::size_t HierarchyState::refinePass() {
    const auto t0 = Clock::now();
    std::vector<Interaction> active;
    const bool initial = !linked;
    if (initial && tree.clusterCount() > 0) {
        active = clusterInitialLinks();
        initialCandidates = active.size();
    } else if (initial) {
        active = initialCandidatePairs();
        initialCandidates = active.size();
    } else {
        active = restorePairs();
        pairs = {};
        pairErrors = {};
    }

    std::vector<Interaction> next;
    next.reserve((initial ? 0 : active.size()) + active.size() / 2);
    std::size_t splits = 0;
    tbb::enumerable_thread_specific<Scratch> scratch;
    std::vector<LinkDecision> dec;
    std::vector<std::uint32_t> nrays;
    std::vector<std::size_t> childStart;
    std::vector<Interaction> children;
    bool firstRound = true;
    // The number of interactions a pass evaluates is known only at its end.
    ProgressReporter report(opts.progress, fmt::format("refinement (pass {})", passes), 0,
                            "interactions");
    while (!active.empty()) {
        const std::size_t n = active.size();
        dec.assign(n, LinkDecision::Accept);
        nrays.assign(n, 0);
        withOracle(opts.oracle, [&](auto oracle) {
            withBasis(opts, [&](auto basis) {
                using E = Evaluator<decltype(oracle), decltype(basis)>;
                tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 16),
                                  [&](const tbb::blocked_range<std::size_t>& range) {
                                      E ev{*this, scratch.local()};
                                      for (std::size_t i = range.begin(); i != range.end(); ++i)
                                          ev(active[i], dec[i], nrays[i]);
                                      report.advance(range.size());
                                  });
            });
        });
        for (std::size_t i = 0; i < n; ++i) rays += nrays[i];

        // Split the chosen elements serially, in id order.
        std::vector<std::uint8_t> mark(std::size_t(tree.size()), 0);
        for (std::size_t i = 0; i < n; ++i) {
            if (dec[i] == LinkDecision::SplitP || dec[i] == LinkDecision::SplitBoth)
                mark[active[i].p] = 1;
            if (dec[i] == LinkDecision::SplitQ) mark[active[i].q] = 1;
        }
        for (int e = 0; e < int(mark.size()); ++e)
            if (mark[e]) tree.subdivide(e);
        growElementArrays();

        childStart.assign(n + 1, 0);
        std::size_t roundSplits = 0;
        for (std::size_t i = 0; i < n; ++i) {
            const Interaction& c = active[i];
            std::size_t k = 0;
            if (dec[i] == LinkDecision::SplitP) {
                k = std::size_t(tree.childCount(c.p));
            } else if (dec[i] == LinkDecision::SplitQ) {
                k = std::size_t(tree.childCount(c.q));
            } else if (dec[i] == LinkDecision::SplitBoth) {
                const std::size_t m = std::size_t(tree.childCount(c.p));
                k = m * (m + 1) / 2;
            } else if (dec[i] == LinkDecision::Accept) {
                next.push_back(c);
            }
            if (k) ++roundSplits;
            childStart[i + 1] = childStart[i] + k;
        }
        if (initial && firstRound) {
            initialLinks = 0;
            for (std::size_t i = 0; i < n; ++i) initialLinks += dec[i] != LinkDecision::Drop;
        }
        firstRound = false;
        splits += roundSplits;
        children.assign(childStart[n], Interaction{});
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 256),
                          [&](const tbb::blocked_range<std::size_t>& range) {
                              for (std::size_t i = range.begin(); i != range.end(); ++i) {
                                  const Interaction& c = active[i];
                                  std::size_t o = childStart[i];
                                  if (dec[i] == LinkDecision::SplitP) {
                                      const int f = tree.firstChild(c.p);
                                      for (int k = 0; k < tree.childCount(c.p); ++k, ++o) {
                                          children[o].p = f + k;
                                          children[o].q = c.q;
                                          children[o].shaftEmpty = c.shaftEmpty;
                                      }
                                  } else if (dec[i] == LinkDecision::SplitQ) {
                                      const int f = tree.firstChild(c.q);
                                      for (int k = 0; k < tree.childCount(c.q); ++k, ++o) {
                                          children[o].p = c.p;
                                          children[o].q = f + k;
                                          children[o].shaftEmpty = c.shaftEmpty;
                                      }
                                  } else if (dec[i] == LinkDecision::SplitBoth) {
                                      // Each pair of children once, and each
                                      // child with itself.
                                      const int f = tree.firstChild(c.p);
                                      for (int a = 0; a < tree.childCount(c.p); ++a)
                                          for (int b = a; b < tree.childCount(c.p); ++b, ++o) {
                                              children[o].p = f + a;
                                              children[o].q = f + b;
                                          }
                                  }
                              }
                          });
        if (2 * (next.size() + children.size()) > opts.maxLinks)
            throw Error(fmt::format(
                "hierarchical radiosity: refinement needs more than {} links (--max-links); "
                "raise the oracle's epsilon or the minimum element area, or the limit",
                opts.maxLinks));
        active.swap(children);
    }
    for (const Scratch& sc : scratch) {
        embreeSeconds += sc.embreeSeconds;
        evalSeconds += sc.evalSeconds;
        shaftTests += sc.shaftTests;
        shaftCulled += sc.shaftCulled;
        evaluations += sc.evaluations;
        quadratureDeepened += sc.quadratureDeepened;
        quadratureRefined += sc.quadratureRefined;
        quadratureKept += sc.quadratureKept;
    }
    expandLinks(std::move(next));
    prepareClusterLinks();
    buildPatchElements();
    linked = true;
    boundsCurrent = false;
    refineSeconds += seconds(t0, Clock::now());
    return splits;
}

}  // namespace hrad::hierarchy
