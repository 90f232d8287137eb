// Internal: evaluation of a link with a cluster at one end or both (Smits,
// Arvo and Greenberg 1994; Sillion 1995), for refinement.cpp.
//
// The transfer. Nodes are seen through bounding spheres (centre c, radius r;
// a cluster's box, a surface element's corners). A link is only evaluated
// between nodes whose spheres are apart, |c_q - c_p| > kClusterSeparation
// (r_p + r_q), and never across a surface's plane (the other sphere must lie
// wholly in front of it); otherwise the cluster end is opened (the larger if
// both are clusters; a surface is split only by the oracle). Then, with w
// the unit vector from c_p to c_q and d the distance,
//     F_pq = A_q k_p k_q / (pi d^2) * V,     F_qp = F_pq A_p / A_q,
// the point-to-point kernel between the centres, where k of a surface is
// its cosine toward the other end and k of a cluster is, by
// HierarchicalOptions::clusterKind (clusterFactor below), either Sillion's
// isotropic factor: the mean over all directions of the fraction of its
// area its members show (1/4 of a one-sided member, 1/2 of a two-sided one;
// HierarchyState::clusterCosine), or the oriented one: the fraction its
// members show toward the other end, sum_m A_m cos+(n_m, w) / A (Smits,
// Arvo and Greenberg 1994 sum the members so). With the oriented factor a
// member m of a receiving cluster gets cos+_m k_q A_q B_q / (pi d^2), its
// own point kernel to the source's centre: for members in one plane seen
// from afar the transfer is exact up to O((r / d)^2). V is the visible fraction of shadow rays
// between points sampled on the two ends (uniform on a surface element;
// on a cluster, a member chosen by its projected area toward the other end
// and a uniform point on it). F_pq is
// capped at min(1, A_q / A_p) so that neither direction sends more than all
// its power. A link is dropped where a cluster end's members show no area
// toward the other end (all face away).
//
// What is conservative and what is not: power is conserved per link (the
// members of a receiving cluster get exactly A_p F_pq B_q, shared by their
// projected area, HierarchyState::clusterIrradiance), and no link reaches
// across a plane or between overlapping volumes. The isotropic factor is an
// average, not a bound: a cluster whose members turn toward (or away from)
// the other end gets too little (or too much); the oriented factor follows
// the members' turn but not their distances to the other end or the
// shadows among them; for either, the oracle's threshold on
// the power a link carries bounds what such a link can get wrong, so the
// error goes to zero with epsilon.
//
// The range for the error-bounds oracle and the radiosity bounds
// (Lischinski, Smits and Greenberg 1994, with clusters): every point pair
// of the two spheres is at least d_min = d - r_p - r_q apart, and the
// direction between them lies within alpha = asin((r_p + r_q) / d) of w, so
// the kernel is at most c_m c_n / (pi d_min^2) for members m, n with c their
// largest cosine within that cone, and
//     F_pq <= sum_m A_m c_m  sum_n A_n c_n / (A_p pi d_min^2),
// capped at 1; the lower bound is 0 (sampled rays prove no visibility). The
// oriented estimate lies in that range (c_m >= cos+(n_m, w), d_min <= d). A
// member of a receiving cluster is bounded by its own c_m, not by the
// cluster's mean (HierarchyState::clusterIrradianceUpper).
#pragma once

#include <hrad/core/sampling.h>
#include <hrad/core/visibility.h>
#include <hrad/hierarchy/hierarchy_state.h>

#include "exposed_sampling.h"
#include "oracles/oracle.h"

#include <algorithm>
#include <chrono>
#include <vector>

namespace hrad::hierarchy {

/// Nodes are linked only when their bounding spheres are this many times
/// their radii apart.
inline constexpr double kClusterSeparation = 2.0;

struct ClusterScratch {
    std::vector<Vec3> poly, pts[2];
    std::vector<int> pid[2];
    std::vector<double> cdf;
    std::vector<SegmentQuery> queries;
    std::vector<std::uint8_t> blocked;
};

/// Where a cluster link is geometrically invalid (overlapping spheres, a
/// plane crossing the other end): open its cluster end (the larger by radius
/// if both are), never a surface, so that proximity alone brings the link
/// down to the patches' own element links and no further.
inline LinkDecision clusterOpen(const HierarchyState& st, int p, int q, double rp, double rq) {
    const bool cp = st.tree.kind(p) == ElementTree::Kind::Cluster;
    const bool cq = st.tree.kind(q) == ElementTree::Kind::Cluster;
    if (cp && cq) return rp >= rq ? LinkDecision::SplitP : LinkDecision::SplitQ;
    return cp ? LinkDecision::SplitP : LinkDecision::SplitQ;
}

/// Open the larger end of a cluster link (by bounding radius): a cluster
/// always opens, a surface element if it may split; Accept if neither.
inline LinkDecision clusterSplit(const HierarchyState& st, int p, int q, double rp, double rq) {
    const bool cp = st.tree.kind(p) == ElementTree::Kind::Cluster || st.canSplit(p);
    const bool cq = st.tree.kind(q) == ElementTree::Kind::Cluster || st.canSplit(q);
    if (!cp && !cq) return LinkDecision::Accept;
    if (cp && cq) return rp >= rq ? LinkDecision::SplitP : LinkDecision::SplitQ;
    return cp ? LinkDecision::SplitP : LinkDecision::SplitQ;
}

/// A uniform point on patch polygon `v` (fan triangles by area).
inline Vec3 samplePatchPoint(std::span<const Vec3> v, double u0, double u1, double u2) {
    double total = 0.0;
    for (std::size_t i = 1; i + 1 < v.size(); ++i)
        total += glm::length(glm::cross(v[i] - v[0], v[i + 1] - v[0]));
    double acc = 0.0;
    std::size_t t = 1;
    for (; t + 2 < v.size(); ++t) {
        acc += glm::length(glm::cross(v[t] - v[0], v[t + 1] - v[0]));
        if (acc >= u0 * total) break;
    }
    double a = u1, b = u2;
    if (a + b > 1.0) {
        a = 1.0 - a;
        b = 1.0 - b;
    }
    return v[0] + a * (v[t] - v[0]) + b * (v[t + 1] - v[0]);
}

/// cos+(n, w) of patch p toward w (|n.w| if two-sided).
inline double patchCosine(const HierarchyState& st, int p, Vec3 w) {
    const double c = glm::dot(st.scene.patches[p].frame.n, w);
    return st.twoSided[p] ? std::abs(c) : std::max(c, 0.0);
}

/// n points on node e with the patch each lies on: stratified on a surface
/// element; on a cluster, a member chosen by its projected area toward `w`
/// (the members that send and receive along the link, so that the rays see
/// other geometry, not the back of the member's own object, which the
/// cluster's factor accounts for), then a uniform point on it.
inline void sampleNode(const HierarchyState& st, int e, Vec3 w, int n, Rng& rng, ClusterScratch& sc,
                       int side) {
    std::vector<Vec3>& out = sc.pts[side];
    std::vector<int>& ids = sc.pid[side];
    out.clear();
    ids.clear();
    if (st.tree.kind(e) == ElementTree::Kind::Surface) {
        // An element holding hidden area on its exposed part
        // (HierarchyState::exposedArea).
        if (st.holdsHidden(e)) {
            exposedPoints(st, e, n, rng, sc.poly, sc.cdf, out);
        } else {
            st.tree.polygon(e, sc.poly);
            stratifiedPoints(PolygonSampler(sc.poly), n, rng, out);
        }
        ids.assign(out.size(), st.tree.patch(e));
        return;
    }
    const std::span<const int> m = st.tree.members(e);
    std::vector<double>& cdf = sc.cdf;
    cdf.resize(m.size());
    double acc = 0.0;
    for (std::size_t k = 0; k < m.size(); ++k) {
        acc += st.scene.patches[m[k]].area * patchCosine(st, m[k], w);
        cdf[k] = acc;
    }
    if (!(acc > 0.0)) return;
    for (int i = 0; i < n; ++i) {
        // Stratified in the member choice.
        const double u = (i + rng.uniform()) / n * acc;
        std::size_t k = std::size_t(std::upper_bound(cdf.begin(), cdf.end(), u) - cdf.begin());
        k = std::min(k, m.size() - 1);
        const int p = m[k];
        const double u0 = rng.uniform(), u1 = rng.uniform(), u2 = rng.uniform();
        out.push_back(samplePatchPoint(st.scene.patches[p].vertices, u0, u1, u2));
        ids.push_back(p);
    }
}

/// Sum of A_m cos+(n_m, w) over the members of cluster e.
inline double projectedArea(const HierarchyState& st, int e, Vec3 w) {
    double s = 0.0;
    for (const int p : st.tree.members(e)) s += st.scene.patches[p].area * patchCosine(st, p, w);
    return s;
}

/// k of cluster e toward unit direction w, whose projected area toward w
/// is `projected` (see the file comment): isotropic or oriented by
/// HierarchicalOptions::clusterKind.
inline double clusterFactor(const HierarchyState& st, int e, double projected) {
    return st.opts.clusterKind == ClusterKind::Oriented ? projected / st.tree.area(e)
                                                        : st.clusterCosine[e];
}

/// The largest cos+ between unit normal n and a direction within angle
/// alpha of unit w (|cos| if two-sided).
inline double coneCosineMax(Vec3 n, Vec3 w, double alpha, bool twoSided) {
    double c = glm::dot(n, w);
    if (twoSided) c = std::abs(c);
    const double theta = std::acos(std::clamp(c, -1.0, 1.0));
    return theta <= alpha ? 1.0 : std::max(std::cos(theta - alpha), 0.0);
}

/// An upper bound of node e's projected area toward any direction within
/// alpha of w: sum of A_m coneCosineMax over its members (its own area and
/// normal for a surface element).
inline double projectedAreaUpper(const HierarchyState& st, int e, Vec3 w, double alpha) {
    if (st.tree.kind(e) == ElementTree::Kind::Surface)
        return st.tree.area(e) * coneCosineMax(st.frame(e).n, w, alpha, st.isTwoSided(e));
    double s = 0.0;
    for (const int p : st.tree.members(e))
        s += st.scene.patches[p].area *
             coneCosineMax(st.scene.patches[p].frame.n, w, alpha, st.twoSided[p] != 0);
    return s;
}

/// Half-angle of the cone of directions between the bounding spheres of a
/// link's ends (radii rp, rq, centres dist apart, dist > rp + rq).
inline double linkConeAngle(double rp, double rq, double dist) {
    return std::asin(std::min(1.0, (rp + rq) / dist));
}

/// The unoccluded factor from p to q of a link with a cluster at one end at
/// least, as evaluateClusterLink takes it before its shadow rays (A_q k_p
/// k_q / (pi d^2), at most min(1, A_q / A_p)); 0 where an end faces away.
/// A link's F over it is the visible fraction its rays found.
inline double clusterLinkUnoccluded(const HierarchyState& st, int p, int q) {
    const ElementTree& t = st.tree;
    const Vec3 d = t.centroid(q) - t.centroid(p);
    const double dist = glm::length(d);
    if (!(dist > 0.0)) return 0.0;
    const Vec3 w = d / dist;
    auto factor = [&](int e, Vec3 dir) {
        if (t.kind(e) == ElementTree::Kind::Cluster)
            return clusterFactor(st, e, projectedArea(st, e, dir));
        const double k = glm::dot(st.frame(e).n, dir);
        return st.isTwoSided(e) ? std::abs(k) : std::max(k, 0.0);
    };
    const double F = t.area(q) * factor(p, w) * factor(q, -w) / (kPi * dist * dist);
    return std::min(F, std::min(1.0, t.area(q) / t.area(p)));
}

/// Evaluates interaction c (a cluster at one end at least, or a node with
/// itself) for oracle O; see the file comment.
template <class O>
void evaluateClusterLink(const HierarchyState& st, ClusterScratch& sc, Interaction& c,
                         LinkDecision& d, std::uint32_t& nrays, double& embreeSeconds) {
    const ElementTree& t = st.tree;
    const int p = c.p, q = c.q;
    c.evaluated = 1;
    if (p == q) {
        d = t.kind(p) == ElementTree::Kind::Cluster ? LinkDecision::SplitBoth : LinkDecision::Drop;
        return;
    }
    const Vec3 cp = t.centroid(p), cq = t.centroid(q);
    const double rp = st.nodeRadius(p), rq = st.nodeRadius(q);
    const double dist = glm::length(cq - cp);
    if (!(dist > kClusterSeparation * (rp + rq))) {
        d = clusterOpen(st, p, q, rp, rq);
        return;
    }
    const Vec3 w = (cq - cp) / std::max(dist, 1e-300);
    const double tol = 1e-9 * st.diameter;
    // k of each end toward the other; a surface must see the other's
    // sphere wholly in front of it.
    bool straddles = false, behind = false;
    auto factor = [&](int e, Vec3 dir, Vec3 otherCentre, double otherRadius) {
        if (t.kind(e) == ElementTree::Kind::Cluster) {
            const double projected = projectedArea(st, e, dir);
            if (!(projected > 0.0)) behind = true;
            return clusterFactor(st, e, projected);
        }
        const Frame& f = st.frame(e);
        double h = glm::dot(otherCentre - f.origin, f.n);
        if (st.isTwoSided(e)) h = std::abs(h);
        if (h + otherRadius <= tol) behind = true;
        if (h - otherRadius <= tol) straddles = true;
        const double k = glm::dot(f.n, dir);
        return st.isTwoSided(e) ? std::abs(k) : std::max(k, 0.0);
    };
    const double kp = factor(p, w, cq, rq);
    const double kq = factor(q, -w, cp, rp);
    if (behind) {
        d = LinkDecision::Drop;
        return;
    }
    if (straddles) {
        d = clusterOpen(st, p, q, rp, rq);
        return;
    }
    const double Ap = t.area(p), Aq = t.area(q);
    double F = Aq * kp * kq / (kPi * dist * dist);
    F = std::min(F, std::min(1.0, Aq / Ap));
    if (!(F > 0.0)) {
        d = LinkDecision::Drop;
        return;
    }
    // The conservative range of the error-bounds oracle and the radiosity
    // bounds (see the file comment): 0 to the kernel's bound summed member
    // by member.
    double hiP = F, hiQ = F * Ap / Aq, loP = hiP, loQ = hiQ;
    if (st.linkRanges) {
        const double alpha = linkConeAngle(rp, rq, dist), dmin = dist - rp - rq;
        const double pair = projectedAreaUpper(st, p, w, alpha) *
                            projectedAreaUpper(st, q, -w, alpha) / (kPi * dmin * dmin);
        hiP = std::min(1.0, pair / Ap);
        hiQ = std::min(1.0, pair / Aq);
        loP = loQ = 0.0;
    }
    LinkContext x{st, p, q, Ap, Aq, st.gathers(p), st.gathers(q)};
    x.Fest = F;
    x.ploLo = loP;
    x.ploHi = hiP;
    x.qloLo = loQ;
    x.qloHi = hiQ;
    auto refine = [&](bool coarse) {
        if (!coarse) return false;
        d = clusterSplit(st, p, q, rp, rq);
        return d != LinkDecision::Accept;
    };
    if (refine(O::refineOnEstimate(x))) return;
    if (refine(O::refineBeforeVisibility(x))) return;
    // Visibility from shadow rays between the two ends.
    std::uint8_t cls = std::uint8_t(LinkVisibility::Full);
    double frac = 1.0;
    if (st.opts.shadowRays > 0) {
        const int n = st.opts.shadowRays;
        Rng rng(hashSeed(t.key(p), t.key(q), st.opts.seed));
        sampleNode(st, p, w, n, rng, sc, 0);
        sampleNode(st, q, -w, n, rng, sc, 1);
        const int m = int(std::min(sc.pts[0].size(), sc.pts[1].size()));
        sc.queries.resize(std::size_t(m));
        for (int i = 0; i < m; ++i)
            sc.queries[i] = SegmentQuery{sc.pts[0][i], sc.pts[1][i], sc.pid[0][i], sc.pid[1][i]};
        sc.blocked.assign(std::size_t(m), 0);
        const auto t0 = std::chrono::steady_clock::now();
        st.vis.occluded(sc.queries, sc.blocked);
        embreeSeconds +=
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        nrays += std::uint32_t(m);
        int open = 0;
        for (int i = 0; i < m; ++i) open += sc.blocked[i] ? 0 : 1;
        frac = m ? double(open) / double(m) : 1.0;
        cls = std::uint8_t(open == 0   ? LinkVisibility::None
                           : open == m ? LinkVisibility::Full
                                       : LinkVisibility::Partial);
    }
    // A surface end holding hidden area sends and receives by its exposed
    // part alone (sampleNode samples it): its exact share of the area
    // scales the fraction (HierarchyState::exposedArea).
    const double exposed = st.exposedFraction(p) * st.exposedFraction(q);
    if (exposed < 1.0) {
        frac *= exposed;
        if (cls == std::uint8_t(LinkVisibility::Full)) cls = std::uint8_t(LinkVisibility::Partial);
    }
    x.frac = frac;
    // Ranges at points of the exposed parts, which hold F scaled to them.
    const double sp = st.exposedScale(p), sq = st.exposedScale(q);
    if (st.linkRanges) {
        x.loP = x.loQ = 0.0;
        x.hiP = std::max(hiP, F * frac * sp);
        x.hiQ = std::max(hiQ, F * frac * Ap / Aq * sq);
    } else {
        x.loP = x.hiP = F * frac * sp;
        x.loQ = x.hiQ = F * frac * Ap / Aq * sq;
    }
    if (refine(O::refineAfterVisibility(x))) return;
    F *= frac;
    if (!(F > 0.0)) {
        d = LinkDecision::Drop;
        return;
    }
    c.F = float(F);
    c.loP = float(x.loP);
    c.hiP = float(x.hiP);
    c.loQ = float(x.loQ);
    c.hiQ = float(x.hiQ);
    c.vis = cls;
    d = LinkDecision::Accept;
}

}  // namespace hrad::hierarchy
