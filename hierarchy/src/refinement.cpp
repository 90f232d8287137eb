// Link refinement (Hanrahan, Salzman and Aupperle 1991, sec. 3) as rounds
// over a flat candidate list: every round evaluates its candidates in
// parallel (each a pure function of its element pair and the current
// solution), then splits the chosen elements serially in id order and
// replaces the split links by their children. Element ids, link order and
// every random number are therefore the same for any thread count.
#include <hrad/core/error.h>
#include <hrad/core/form_factor.h>
#include <hrad/core/log.h>
#include <hrad/core/sampling.h>
#include <hrad/hierarchy/hierarchy_state.h>
#include <hrad/hierarchy/element_form_factor.h>
#include <hrad/hierarchy/kernel_bounds.h>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <numeric>
#include <cstdlib>

namespace hrad {

namespace {

using Clock = std::chrono::steady_clock;

double seconds(Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double>(b - a).count();
}

struct Scratch {
    std::vector<Vec3> R, S;
    Shaft shaft;
    std::vector<Vec3> pr, ps;
    std::vector<double> cdf;
    std::vector<int> perm;
    std::vector<SegmentQuery> queries;
    std::vector<std::uint8_t> blocked;
    double embreeSeconds = 0.0, evalSeconds = 0.0;
    std::uint64_t shaftTests = 0, shaftCulled = 0, evaluations = 0;
};

/// n stratified, jittered points on convex polygon `poly`: a k x m grid on
/// the unit square mapped by area-weighted fan triangles (as stratifiedPoints
/// in core, without its allocations).
void stratified(std::span<const Vec3> poly, int n, Rng& rng, std::vector<double>& cdf,
                std::vector<Vec3>& out) {
    cdf.clear();
    double acc = 0.0;
    for (std::size_t i = 1; i + 1 < poly.size(); ++i) {
        acc += glm::length(glm::cross(poly[i] - poly[0], poly[i + 1] - poly[0]));
        cdf.push_back(acc);
    }
    for (double& c : cdf) c /= acc;
    int k = int(std::sqrt(double(n)));
    while (n % k) --k;
    const int m = n / k;
    out.clear();
    for (int i = 0; i < k; ++i)
        for (int j = 0; j < m; ++j) {
            const double u1 = (i + rng.uniform()) / k, u2 = (j + rng.uniform()) / m;
            std::size_t t = std::lower_bound(cdf.begin(), cdf.end(), u1) - cdf.begin();
            t = std::min(t, cdf.size() - 1);
            const double lo = t ? cdf[t - 1] : 0.0, hi = cdf[t];
            const double s = hi > lo ? (u1 - lo) / (hi - lo) : 0.5;
            const double r = std::sqrt(std::clamp(s, 0.0, 1.0));
            out.push_back((1.0 - r) * poly[0] + r * (1.0 - u2) * poly[t + 1] + r * u2 * poly[t + 2]);
        }
}

struct Evaluator {
    const HierarchyState& st;
    Scratch& sc;

    /// Shadow-ray visibility of the pair: the visible fraction, its class
    /// and whether the shaft proved it unoccluded.
    double visibility(int r, int s, std::uint8_t& cls, std::uint32_t& nrays, bool& shaftEmpty) {
        const int pr = st.tree.patch(r), ps = st.tree.patch(s);
        shaftEmpty = false;
        if (st.opts.shaftCulling || st.opts.bounds == BoundVariant::Conservative) {
            buildShaft(sc.R, sc.S, st.shaftBuildTol, sc.shaft);
            ++sc.shaftTests;
            shaftEmpty = !st.bvh.mayBlock(sc.shaft, pr, ps);
            if (shaftEmpty) ++sc.shaftCulled;
        }
        if ((shaftEmpty && st.opts.shaftCulling) || st.opts.shadowRays <= 0) {
            cls = std::uint8_t(LinkVisibility::Full);
            return 1.0;
        }
        const int n = st.opts.shadowRays;
        Rng rng(hashSeed(st.tree.key(r), st.tree.key(s), st.opts.seed));
        stratified(sc.R, n, rng, sc.cdf, sc.pr);
        stratified(sc.S, n, rng, sc.cdf, sc.ps);
        sc.perm.resize(n);
        std::iota(sc.perm.begin(), sc.perm.end(), 0);
        for (int i = n - 1; i > 0; --i) {
            const int j = std::min(int(rng.uniform() * (i + 1)), i);
            std::swap(sc.perm[i], sc.perm[j]);
        }
        sc.queries.resize(n);
        for (int i = 0; i < n; ++i) sc.queries[i] = SegmentQuery{sc.pr[i], sc.ps[sc.perm[i]], pr, ps};
        sc.blocked.assign(n, 0);
        const auto t0 = Clock::now();
        st.vis.occluded(sc.queries, sc.blocked);
        sc.embreeSeconds += seconds(t0, Clock::now());
        nrays += std::uint32_t(n);
        int open = 0;
        for (int i = 0; i < n; ++i) open += sc.blocked[i] ? 0 : 1;
        cls = std::uint8_t(open == 0   ? LinkVisibility::None
                           : open == n ? LinkVisibility::Full
                                       : LinkVisibility::Partial);
        return double(open) / double(n);
    }

    void operator()(LinkCandidate& c, LinkDecision& d, std::uint32_t& nrays) {
        nrays = 0;
        if (c.evaluated) {
            d = st.judge(c);
            return;
        }
        const auto t0 = Clock::now();
        ++sc.evaluations;
        evaluateNew(c, d, nrays);
        sc.evalSeconds += seconds(t0, Clock::now());
    }

    void evaluateNew(LinkCandidate& c, LinkDecision& d, std::uint32_t& nrays) {
        const ElementTree& t = st.tree;
        const int r = c.r, s = c.s;
        const int pr = t.patch(r), ps = t.patch(s);
        const Patch& PR = st.scene.patches[pr];
        const Patch& PS = st.scene.patches[ps];
        t.polygon(r, sc.R);
        t.polygon(s, sc.S);
        Vec3 nr = PR.frame.n, ns = PS.frame.n;
        if (st.twoSided[pr] && glm::dot(t.centroid(s) - PR.frame.origin, nr) < 0.0) nr = -nr;
        if (st.twoSided[ps] && glm::dot(t.centroid(r) - PS.frame.origin, ns) < 0.0) {
            ns = -ns;
            std::reverse(sc.S.begin(), sc.S.end());
        }
        double hs = -kInf, hr = -kInf;
        for (const Vec3& v : sc.S) hs = std::max(hs, glm::dot(v - sc.R[0], nr));
        for (const Vec3& v : sc.R) hr = std::max(hr, glm::dot(v - sc.S[0], ns));
        c.evaluated = 1;
        const double ftol = 1e-9 * st.diameter;
        if (hs <= ftol || hr <= ftol) {
            d = LinkDecision::Drop;
            return;
        }
        const HierarchicalOptions& o = st.opts;
        const double Ar = t.area(r), As = t.area(s);

        // Five samples first (corners and centre of a quad): enough for
        // every decision to split, which then costs no rays.
        const ElementFormFactor base = elementFormFactor(sc.R, nr, sc.S, ns, 1.0, 0);
        if (o.oracle == Oracle::F) {
            // Hanrahan and Salzman 1990: both elements small as seen from the other.
            if (std::max(base.mean, base.mean * Ar / As) > o.fEpsilon) {
                d = st.chooseSplit(r, s);
                if (d != LinkDecision::Accept) return;
            }
        }
        // Range of the unoccluded point-to-element factor over the receiver.
        double ulo = base.lo, uhi = base.hi;
        if (st.linkRanges && o.bounds == BoundVariant::Conservative) {
            const FormFactorRange cr = conservativeFormFactorRange(sc.R, nr, sc.S, ns, As);
            ulo = std::min(ulo, cr.lo);
            uhi = std::max(uhi, cr.hi);
        }
        if (!(uhi > 0.0)) {
            d = LinkDecision::Drop;
            return;
        }
        const double eps = (o.oracle == Oracle::BF ? o.bfEpsilon : o.boundsEpsilon) * st.powerScale;
        const Color& rho = st.rho[pr];
        const Color& bs = st.oracleSourceRadiosity(s);
        auto boundsError = [&](double lo, double hi) {
            return maxComponent(rho * bs) * (hi - lo) * Ar;
        };
        double share = 0.0;
        // Too coarse even if unoccluded (for the conservative variant the rays
        // only give the transport, never the range).
        if (o.oracle == Oracle::Bounds && boundsError(ulo, uhi) > eps) {
            d = st.chooseSplit(r, s);
            if (d != LinkDecision::Accept) return;
        }

        std::uint8_t cls = 0;
        bool shaftEmpty = false;
        const double frac = visibility(r, s, cls, nrays, shaftEmpty);
        if (o.oracle == Oracle::BF && maxComponent(bs) * base.mean * frac * Ar > eps) {
            d = st.chooseSplit(r, s);
            if (d != LinkDecision::Accept) return;
        }
        double lo = 0.0, hi = 0.0;
        if (st.linkRanges) {
            if (o.bounds == BoundVariant::Estimated) {
                lo = cls == std::uint8_t(LinkVisibility::Full) ? ulo : 0.0;
                hi = cls == std::uint8_t(LinkVisibility::None) ? 0.0 : uhi;
            } else {
                lo = shaftEmpty ? ulo : 0.0;
                hi = uhi;
            }
            if (o.oracle == Oracle::Bounds &&
                st.boundsError(r, s, lo, hi, base.mean * frac, &share) > eps) {
                d = st.splitForError(r, s, share);
                if (d != LinkDecision::Accept) return;
            }
        }
        // Accepted: the transported form factor, adaptively near the source.
        double F = 0.0;
        if (frac > 0.0) {
            const ElementFormFactor full = elementFormFactor(
                sc.R, nr, sc.S, ns, o.quadratureTolerance, o.quadratureDepth);
            F = full.mean * frac;
            if (false && st.linkRanges && o.bounds == BoundVariant::Estimated) {
                if (cls == std::uint8_t(LinkVisibility::Full)) lo = std::min(lo, full.lo);
                if (cls != std::uint8_t(LinkVisibility::None)) hi = std::max(hi, full.hi);
            }
        }
        if (st.linkRanges) {
            lo = std::min(lo, F);
            hi = std::max(hi, F);
        } else {
            lo = hi = F;
        }
        if (!(hi > 0.0)) {
            d = LinkDecision::Drop;
            return;
        }
        c.F = float(F);
        c.lo = float(lo);
        c.hi = float(hi);
        c.vis = cls;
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

LinkDecision HierarchyState::chooseSplit(int r, int s) const {
    const bool cr = canSplit(r), cs = canSplit(s);
    if (!cr && !cs) return LinkDecision::Accept;
    if (cr && cs) return tree.area(r) >= tree.area(s) ? LinkDecision::SplitReceiver
                                                      : LinkDecision::SplitSource;
    return cr ? LinkDecision::SplitReceiver : LinkDecision::SplitSource;
}

double HierarchyState::boundsError(int r, int s, double lo, double hi, double F,
                                   double* sourceShare) const {
    const Color& rh = rho[tree.patch(r)];
    const Color kernel = rh * oracleSourceRadiosity(s) * (hi - lo);
    const Color source = rh * (Bmax[s] - Bmin[s]) * F;
    const Color total = kernel + source;
    int c = total.x >= total.y && total.x >= total.z ? 0 : (total.y >= total.z ? 1 : 2);
    if (sourceShare) *sourceShare = total[c] > 0.0 ? source[c] / total[c] : 0.0;
    static const double l2 = std::getenv("L2NORM") ? 1.0 : 0.0;
    const double w = l2 > 0 ? std::sqrt(totalArea / tree.area(r)) : 1.0;
    return total[c] * tree.area(r) * w;
}

LinkDecision HierarchyState::splitForError(int r, int s, double sourceShare) const {
    // Mostly the source's variation: only splitting the source helps.
    if (sourceShare > 0.5 && canSplit(s)) return LinkDecision::SplitSource;
    return chooseSplit(r, s);
}

LinkDecision HierarchyState::judge(const LinkCandidate& c) const {
    const double Ar = tree.area(c.r);
    switch (opts.oracle) {
        case Oracle::F:
            return LinkDecision::Accept;
        case Oracle::BF:
            if (maxComponent(B[c.s]) * double(c.F) * Ar > opts.bfEpsilon * powerScale)
                return chooseSplit(c.r, c.s);
            return LinkDecision::Accept;
        case Oracle::Bounds: {
            double share = 0.0;
            if (boundsError(c.r, c.s, c.lo, c.hi, c.F, &share) > opts.boundsEpsilon * powerScale)
                return splitForError(c.r, c.s, share);
            return LinkDecision::Accept;
        }
    }
    return LinkDecision::Accept;
}

std::size_t HierarchyState::refinePass() {
    const auto t0 = Clock::now();
    std::vector<LinkCandidate> active;
    const bool initial = !linked;
    if (initial) {
        const int np = tree.patchCount();
        const double tol = 1e-9 * diameter;
        for (int r = 0; r < np; ++r) {
            if (!(maxComponent(rho[r]) > 0.0)) continue;  // a black receiver gathers nothing
            for (int s = 0; s < np; ++s) {
                if (s == r || !patchesFace(*this, r, s, tol)) continue;
                if (active.size() >= opts.maxInitialLinks)
                    throw Error(fmt::format(
                        "hierarchical radiosity: more than {} candidate initial links (ordered "
                        "pairs of facing patches) among {} patches; the initial linking is "
                        "quadratic in the patch count. Merge small patches, or raise the "
                        "limit (--max-initial-links)",
                        opts.maxInitialLinks, np));
                LinkCandidate c;
                c.r = r;
                c.s = s;
                active.push_back(c);
            }
        }
        initialCandidates = active.size();
    } else {
        active.resize(links.size());
        for (std::size_t i = 0; i < links.size(); ++i) {
            LinkCandidate& c = active[i];
            c.r = links.receiver[i];
            c.s = links.source[i];
            c.F = links.formFactor[i];
            c.lo = links.lower[i];
            c.hi = links.upper[i];
            c.vis = links.visibility[i];
            c.evaluated = 1;
        }
    }

    LinkSet next;
    next.reserve(links.size() + active.size() / 2);
    std::size_t splits = 0;
    tbb::enumerable_thread_specific<Scratch> scratch;
    std::vector<LinkDecision> dec;
    std::vector<std::uint32_t> nrays;
    std::vector<std::size_t> childStart;
    std::vector<LinkCandidate> children;
    bool firstRound = true;
    while (!active.empty()) {
        const std::size_t n = active.size();
        dec.assign(n, LinkDecision::Accept);
        nrays.assign(n, 0);
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 16),
                          [&](const tbb::blocked_range<std::size_t>& range) {
                              Evaluator ev{*this, scratch.local()};
                              for (std::size_t i = range.begin(); i != range.end(); ++i)
                                  ev(active[i], dec[i], nrays[i]);
                          });
        for (std::size_t i = 0; i < n; ++i) rays += nrays[i];

        // Split the chosen elements serially, in id order.
        std::vector<std::uint8_t> mark(std::size_t(tree.size()), 0);
        std::size_t roundSplits = 0;
        for (std::size_t i = 0; i < n; ++i) {
            if (dec[i] == LinkDecision::SplitReceiver) mark[active[i].r] = 1;
            if (dec[i] == LinkDecision::SplitSource) mark[active[i].s] = 1;
        }
        for (int e = 0; e < int(mark.size()); ++e)
            if (mark[e]) tree.subdivide(e);
        growElementArrays();

        childStart.assign(n + 1, 0);
        for (std::size_t i = 0; i < n; ++i) {
            const LinkCandidate& c = active[i];
            std::size_t k = 0;
            if (dec[i] == LinkDecision::SplitReceiver) {
                k = std::size_t(tree.childCount(c.r));
            } else if (dec[i] == LinkDecision::SplitSource) {
                k = std::size_t(tree.childCount(c.s));
            } else if (dec[i] == LinkDecision::Accept) {
                next.push(c.r, c.s, c.F, c.lo, c.hi, c.vis);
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
        children.assign(childStart[n], LinkCandidate{});
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 256),
                          [&](const tbb::blocked_range<std::size_t>& range) {
                              for (std::size_t i = range.begin(); i != range.end(); ++i) {
                                  const LinkCandidate& c = active[i];
                                  std::size_t o = childStart[i];
                                  if (dec[i] == LinkDecision::SplitReceiver) {
                                      const int f = tree.firstChild(c.r);
                                      for (int k = 0; k < tree.childCount(c.r); ++k, ++o) {
                                          children[o].r = f + k;
                                          children[o].s = c.s;
                                      }
                                  } else if (dec[i] == LinkDecision::SplitSource) {
                                      const int f = tree.firstChild(c.s);
                                      for (int k = 0; k < tree.childCount(c.s); ++k, ++o) {
                                          children[o].r = c.r;
                                          children[o].s = f + k;
                                      }
                                  }
                              }
                          });
        if (next.size() + children.size() > opts.maxLinks)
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
    }
    links = std::move(next);
    links.sortByReceiver(tree.size());
    buildPatchElements();
    linked = true;
    boundsCurrent = false;
    refineSeconds += seconds(t0, Clock::now());
    return splits;
}

}  // namespace hrad
