#include <hrad/core/lambert_kernel.h>
#include <hrad/hierarchy/folded_gather.h>
#include <hrad/hierarchy/hierarchy_state.h>

#include "source_moments.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>

namespace hrad::hierarchy {

namespace {

double binomial(int n, int k) {
    if (k < 0 || k > n) return 0.0;
    double b = 1.0;
    for (int i = 1; i <= k; ++i) b = b * double(n - k + i) / double(i);
    return b;
}

/// The first moment M of source s's radiosity about its centroid, per
/// channel its length (source_moments.h's m in the source's frame).
Color firstMomentLength(const HierarchyState& st, int s) {
    Color m[2];
    if (!firstMoments(st, s, m)) return Color(0.0);
    return glm::sqrt(m[0] * m[0] + m[1] * m[1]);
}

/// A link folded with a factor 0 over its field's element, in fieldLinks_:
/// the gather skips it, the field adds nothing for it.
constexpr std::uint32_t kZeroLink = 1u << 31;

/// The geometry of a link's source that the conditions on a rectangle read.
struct FoldSource {
    bool cluster = false, leaf = false;
    bool front = false;   ///< wholly on or above the receiver's plane
    bool below = false;   ///< wholly below it: a factor 0 at every point
    bool smooth = false;  ///< may fold with its factor (else only where 0)
    Vec3 c{0.0}, n{0.0};
    double rho = 0.0;    ///< radius about c (0 for a cluster: its factor is c's)
    double scale = 0.0;  ///< A_s, or A_s times the cluster's cosine
};

/// An element's bounding rectangle in its plane.
struct FoldRect {
    Vec2 lo{kInf}, hi{-kInf};
    Vec3 c{0.0}, corners[4];
    double rho = 0.0, a = 0.0;  ///< half-diagonal, largest half-width
};

FoldRect foldRect(const ElementTree& t, const Frame& f, int e) {
    FoldRect r;
    for (const Vec2& q : t.polygon2d(e)) {
        r.lo = glm::min(r.lo, q);
        r.hi = glm::max(r.hi, q);
    }
    const Vec2 half = 0.5 * (r.hi - r.lo);
    r.a = std::max(half.x, half.y);
    r.rho = glm::length(half);
    r.c = f.toWorld(0.5 * (r.lo + r.hi));
    r.corners[0] = f.toWorld(r.lo);
    r.corners[1] = f.toWorld({r.hi.x, r.lo.y});
    r.corners[2] = f.toWorld(r.hi);
    r.corners[3] = f.toWorld({r.lo.x, r.hi.y});
    return r;
}

/// The interpolation bound of the file comment relative to Fmax, and Fmax
/// (the largest point factor over the rectangle); rel = inf where a
/// condition fails.
struct FoldCheck {
    double rel = kInf, Fmax = 0.0, q = 0.0, rMin = 0.0;
    bool zero = false;  ///< the factor is 0 over the rectangle
};

}  // namespace


FoldedGather::FoldedGather(const HierarchyState& st, bool reflectedOnly,
                           std::span<const Color> sourceB, std::span<const double> linkFractions,
                           double descendFactor, bool foldPartial, const GatherFoldOptions& opts)
    : st_(st), reflectedOnly_(reflectedOnly), sourceB_(sourceB), linkFractions_(linkFractions),
      nodes1_(std::clamp(opts.degree, 1, 15) + 1) {
    const auto t0 = std::chrono::steady_clock::now();
    const ElementTree& t = st.tree;
    const LinkSet& L = st.links;
    field_.assign(std::size_t(t.size()), -1);
    fieldLinkOffset_.assign(1, 0);
    if (!(opts.tolerance > 0.0)) return;
    std::vector<std::uint8_t> eligible(std::size_t(t.size()), 0);
    if (linkFractions.size() != L.size() || opts.raySources <= 0) foldPartial = false;
    // Leaves below each element; children have larger ids than parents.
    std::vector<int> leavesBelow(std::size_t(t.size()), 0);
    for (int e = t.size() - 1; e >= 0; --e) {
        if (t.isLeaf(e)) leavesBelow[e] = 1;
        if (t.kind(e) == ElementTree::Kind::Surface && t.parent(e) >= 0)
            leavesBelow[t.parent(e)] += leavesBelow[e];
    }
    for (int e = 0; e < t.size(); ++e)
        eligible[e] = t.kind(e) == ElementTree::Kind::Surface && !t.isLeaf(e) &&
                       leavesBelow[e] >= opts.minLeaves;
    const int N = nodes1_;
    const double lambda = 1.0 + (2.0 / kPi) * std::log(double(N));
    const double Dpoly = binomial(N + 3, 3) + binomial(N + 2, 3);
    const double Dcluster = binomial(N + 2, 2);
    const double Dmoment = 2.0 * binomial(N + 3, 3) + binomial(N + 2, 3) +
                           4.0 * (binomial(N + 5, 5) + 2.0 * binomial(N + 4, 5) +
                                  binomial(N + 3, 5));
    const bool isotropic = st.opts.clusterKind == ClusterKind::Isotropic;
    const int maxDepth = std::clamp(opts.maxDepth, 0, 120);
    auto source = [&](std::uint32_t l, std::vector<Vec3>& poly, FoldSource& src) {
        const int r = L.receiver[l], s = L.source[l];
        const Frame& f = st.frame(r);
        const Vec3 n = st.scene.patches[t.patch(r)].normal();
        src.cluster = t.kind(s) == ElementTree::Kind::Cluster;
        src.leaf = t.isLeaf(s);
        src.c = t.centroid(s);
        src.smooth = L.visibility[l] == std::uint8_t(LinkVisibility::Full) || foldPartial;
        if (src.cluster) {
            // The point factor of the cluster's centre: smooth where the
            // centre is in front of the plane, 0 where it is behind.
            const double h = glm::dot(n, src.c - f.origin);
            src.front = h > 0.0;
            src.below = h < 0.0;
            src.smooth = src.smooth && isotropic;
            src.scale = t.area(s) * st.clusterCosine[s];
            src.rho = 0.0;
        } else {
            if (st.isTwoSided(s)) return false;
            t.polygon(s, poly);
            src.n = st.frame(s).n;
            src.rho = 0.0;
            src.front = src.below = true;
            for (const Vec3& y : poly) {
                src.rho = std::max(src.rho, glm::length(y - src.c));
                const double h = glm::dot(n, y - f.origin);
                src.front = src.front && h >= 0.0;
                src.below = src.below && h < 0.0;
            }
            src.scale = t.area(s);
        }
        return src.below || (src.front && src.smooth);
    };
    auto check = [&](const FoldSource& src, const FoldRect& R) {
        FoldCheck c;
        // Wholly below the plane, or the rectangle wholly behind a one-sided
        // source: the factor is 0 at every point (the gather skips it).
        if (src.below) {
            c.zero = true;
            c.rel = 0.0;
            return c;
        }
        if (!src.cluster) {
            int behind = 0;
            for (const Vec3& x : R.corners) behind += glm::dot(src.n, x - src.c) < 0.0;
            if (behind == 4) {
                c.zero = true;
                c.rel = 0.0;
                return c;
            }
            for (const Vec3& x : R.corners)
                if (!(glm::dot(src.n, x - src.c) > 0.0)) return c;
        }
        if (!src.front || !src.smooth) return c;
        c.rMin = glm::length(src.c - R.c) - src.rho - R.rho;
        if (!(c.rMin > 0.0)) return c;
        c.Fmax = src.scale / (kPi * c.rMin * c.rMin);
        // Never opened into its children at a point of the rectangle.
        if ((!src.leaf || src.cluster) && !(c.Fmax <= descendFactor)) return c;
        if (!(c.Fmax < 1.0)) return c;
        c.q = std::pow(R.a / (2.0 * c.rMin), double(N));
        c.rel = 2.0 * (src.cluster ? Dcluster : Dpoly) * (1.0 + lambda) * c.q;
        return c;
    };
    // Per link of an eligible receiver: the cut of its eligible subtree
    // where the conditions first hold, top-down (links are per receiver, so
    // receivers write disjoint ranges of `pairs`).
    std::vector<int> receivers;
    for (int e = 0; e < t.size(); ++e)
        if (eligible[e] && e + 1 < int(L.offset.size()) && L.offset[e + 1] > L.offset[e])
            receivers.push_back(e);
    const double tol = opts.tolerance;
    std::vector<std::vector<std::pair<int, std::uint32_t>>> pairs(receivers.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, receivers.size(), 8), [&](
                                                                                  const auto& r) {
        std::vector<Vec3> poly;
        std::vector<std::pair<int, int>> stack;  // element, depth below the receiver
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
            const int e = receivers[i];
            const Frame& f = st.frame(e);
            for (std::uint32_t l = L.offset[e]; l < L.offset[e + 1]; ++l) {
                FoldSource src;
                if (!source(l, poly, src)) {
                    continue;
                }
                stack.assign(1, {e, 0});
                while (!stack.empty()) {
                    const auto [a, d] = stack.back();
                    stack.pop_back();
                    const FoldCheck c = check(src, foldRect(t, f, a));
                    if (c.rel <= tol) {
                        pairs[i].push_back({a, c.zero ? l | kZeroLink : l});
                        continue;
                    }
                    if (d < maxDepth)
                        for (int k = t.firstChild(a); k < t.firstChild(a) + t.childCount(a); ++k)
                            if (eligible[k]) stack.push_back({k, d + 1});
                }
            }
        }
    });
    // The fields, by element, each with its links ascending.
    std::vector<std::pair<int, std::uint32_t>> all;
    for (auto& p : pairs) {
        all.insert(all.end(), p.begin(), p.end());
        std::vector<std::pair<int, std::uint32_t>>().swap(p);
    }
    std::sort(all.begin(), all.end());
    // Partly visible links: the unfolded gather casts rays to the
    // raySources brightest by unoccluded contribution F B at each point, so
    // a partly visible link folds at D only where its largest contribution
    // over D is below the raySources-th largest at D's centre among the
    // partly visible links of D's path: the sources that cast rays there
    // still do.
    if (foldPartial) {
        std::vector<std::size_t> starts;
        for (std::size_t k = 0; k < all.size(); ++k)
            if (k == 0 || all[k].first != all[k - 1].first) starts.push_back(k);
        starts.push_back(all.size());
        std::vector<std::uint8_t> keep(all.size(), 1);
        auto value = [&](int s) {
            Color b = sourceB.empty() ? st.B[s] : sourceB[s];
            if (reflectedOnly) b -= st.emission(s);
            return luminance(b);
        };
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, starts.size() - 1, 4), [&](
                                                                                        const auto& r) {
            std::vector<Vec3> poly;
            std::vector<double> w;
            for (std::size_t g = r.begin(); g != r.end(); ++g) {
                const int D = all[starts[g]].first;
                bool partial = false;
                for (std::size_t k = starts[g]; k < starts[g + 1]; ++k) {
                    const std::uint32_t l = all[k].second;
                    partial = partial || ((l & kZeroLink) == 0 &&
                                          L.visibility[l] != std::uint8_t(LinkVisibility::Full));
                }
                if (!partial) continue;
                const Frame& f = st.frame(D);
                const Vec3 n = st.scene.patches[t.patch(D)].normal();
                const FoldRect R = foldRect(t, f, D);
                w.clear();
                // Link l's unoccluded contribution at the centre, a
                // polygon's by its point-source form A cos cos / (pi r^2)
                // (a ranking, which needs no arc tangents).
                auto weight = [&](std::uint32_t l) {
                        const int s = L.source[l];
                        double F = 0.0;
                        if (t.kind(s) == ElementTree::Kind::Cluster) {
                            const Vec3 d = t.centroid(s) - R.c;
                            const double r2 = glm::dot(d, d);
                            if (r2 > 0.0)
                                F = std::min(1.0, t.area(s) * st.clusterCosine[s] *
                                                      std::max(glm::dot(n, d), 0.0) /
                                                      (kPi * r2 * std::sqrt(r2)));
                        } else if (!st.isTwoSided(s)) {
                            const Vec3 d = t.centroid(s) - R.c;
                            const double r2 = glm::dot(d, d);
                            if (r2 > 0.0)
                                F = t.area(s) * std::max(glm::dot(n, d), 0.0) *
                                    std::max(-glm::dot(st.frame(s).n, d), 0.0) /
                                    (kPi * r2 * r2);
                        }
                        return F > 0.0 ? F * value(s) : 0.0;
                };
                for (int a = D; a >= 0; a = t.parent(a)) {
                    if (a + 1 >= int(L.offset.size())) continue;
                    for (std::uint32_t l = L.offset[a]; l < L.offset[a + 1]; ++l) {
                        if (L.visibility[l] == std::uint8_t(LinkVisibility::Full)) continue;
                        const double x = weight(l);
                        if (x > 0.0) w.push_back(x);
                    }
                }
                const std::size_t K = std::size_t(opts.raySources);
                double W = 0.0;
                if (w.size() > K) {
                    std::nth_element(w.begin(), w.begin() + std::ptrdiff_t(K - 1), w.end(),
                                     std::greater<>());
                    W = w[K - 1];
                }
                std::vector<Vec3> spoly;
                for (std::size_t k = starts[g]; k < starts[g + 1]; ++k) {
                    const std::uint32_t l = all[k].second;
                    if ((l & kZeroLink) != 0 ||
                        L.visibility[l] == std::uint8_t(LinkVisibility::Full))
                        continue;
                    // Its largest over D, from the centre's by the distance's
                    // range to the fourth power (the kernel's 1/r^2 and
                    // both cosines' 1/r).
                    FoldSource src;
                    source(l, spoly, src);
                    const double r = glm::length(src.c - R.c) - src.rho;
                    const double grow = std::pow((r + R.rho) / (r - R.rho), 4.0);
                    if (!(r > R.rho) || !(weight(l) * grow < W)) keep[k] = 0;
                }
            }
        });
        std::size_t m = 0;
        for (std::size_t k = 0; k < all.size(); ++k)
            if (keep[k]) all[m++] = all[k];
        keptBright_ = all.size() - m;
        all.resize(m);
    }
    // Per field its links with a factor first, then those with none (the
    // sort puts kZeroLink last).
    for (std::size_t k = 0; k < all.size(); ++k) {
        if (k == 0 || all[k].first != all[k - 1].first) {
            field_[all[k].first] = int(elements_.size());
            elements_.push_back(all[k].first);
            if (k > 0) fieldLinkOffset_.push_back(fieldLinks_.size());
            fieldSmooth_.push_back(0);
        }
        const bool zero = (all[k].second & kZeroLink) != 0;
        fieldLinks_.push_back(all[k].second & ~kZeroLink);
        zeroFolded_ += zero;
        if (!zero) fieldSmooth_.back() += 1;
    }
    if (!all.empty()) fieldLinkOffset_.push_back(fieldLinks_.size());
    linksFolded_ = fieldLinks_.size();
    {
        std::vector<std::uint8_t> any(L.size(), 0);
        for (const std::uint32_t l : fieldLinks_) any[l] = 1;
        for (const std::uint8_t a : any) linksFoldable_ += a;
    }
    lo_.resize(elements_.size());
    hi_.resize(elements_.size());
    bound_.assign(elements_.size(), Color(0.0));
    // The folded sum at the Chebyshev points of the first kind
    // x_i = cos(pi (i + 1/2) / N), then the coefficients of
    // sum_jk c_jk T_j(xi) T_k(eta) that interpolate them (the discrete
    // cosine transform; Trefethen 2013, ch. 3).
    const std::size_t nn = std::size_t(N) * std::size_t(N);
    coef_.assign(elements_.size() * nn, Color(0.0));
    std::vector<double> node(static_cast<std::size_t>(N));
    std::vector<double> Tm(nn);  // Tm[j N + i] = T_j(x_i)
    for (int i = 0; i < N; ++i) node[i] = std::cos(kPi * (i + 0.5) / N);
    for (int j = 0; j < N; ++j)
        for (int i = 0; i < N; ++i) Tm[std::size_t(j * N + i)] = std::cos(j * kPi * (i + 0.5) / N);
    std::vector<double> relBound(elements_.size(), 0.0);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, elements_.size(), 16), [&](
                                                                                    const auto& r) {
        std::vector<Color> val(nn), tmp(nn);
        std::vector<Vec3> poly, xs(nn);
        std::vector<double> F;
        for (std::size_t fi = r.begin(); fi != r.end(); ++fi) {
            const int e = elements_[fi];
            const Frame& f = st.frame(e);
            const Vec3 n = st.scene.patches[t.patch(e)].normal();
            const FoldRect R = foldRect(t, f, e);
            lo_[fi] = R.lo;
            hi_[fi] = R.hi;
            const std::span<const std::uint32_t> links = smoothLinks(e);
            // The bound of each link's contribution at this rectangle: F v b,
            // and the moment term.
            Color bound(0.0);
            for (const std::uint32_t l : links) {
                FoldSource src;
                source(l, poly, src);
                const FoldCheck c = check(src, R);
                const int s = L.source[l];
                const bool full = L.visibility[l] == std::uint8_t(LinkVisibility::Full);
                Color bv = sourceB.empty() ? st.B[s] : sourceB[s];
                if (reflectedOnly) bv -= st.emission(s);
                const double v =
                    full ? 1.0 : (linkFractions[l] >= 0.0 ? linkFractions[l] : 0.5);
                bound += c.rel * c.Fmax * v * glm::abs(bv);
                if (full && !src.cluster) {
                    Color scale(1.0);
                    if (!sourceB.empty()) {
                        const Color ref = reflectedOnly ? st.B[s] - st.emission(s) : st.B[s];
                        for (int k = 0; k < 3; ++k)
                            scale[k] = ref[k] > 0.0 ? std::max(bv[k], 0.0) / ref[k] : 0.0;
                    }
                    bound += (2.0 * Dmoment * (1.0 + lambda) * c.q * t.area(s) /
                              (kPi * c.rMin * c.rMin * c.rMin)) *
                             scale * firstMomentLength(st, s);
                }
            }
            bound_[fi] = bound;
            const Vec2 mid = 0.5 * (R.lo + R.hi), half = 0.5 * (R.hi - R.lo);
            for (int i = 0; i < N; ++i)
                for (int k = 0; k < N; ++k)
                    xs[std::size_t(i * N + k)] =
                        f.toWorld(mid + Vec2(half.x * node[i], half.y * node[k]));
            std::fill(val.begin(), val.end(), Color(0.0));
            for (const std::uint32_t l : links) addContributions(l, xs.data(), nn, n, val.data(), F);
            double largest = 0.0;
            for (const Color& h : val) largest = std::max(largest, maxComponent(h));
            // Along the first axis, then the second.
            for (int j = 0; j < N; ++j)
                for (int k = 0; k < N; ++k) {
                    Color c(0.0);
                    for (int i = 0; i < N; ++i)
                        c += Tm[std::size_t(j * N + i)] * val[std::size_t(i * N + k)];
                    tmp[std::size_t(j * N + k)] = c * ((j == 0 ? 1.0 : 2.0) / N);
                }
            Color* out = coef_.data() + fi * nn;
            for (int j = 0; j < N; ++j)
                for (int m = 0; m < N; ++m) {
                    Color c(0.0);
                    for (int k = 0; k < N; ++k)
                        c += Tm[std::size_t(m * N + k)] * tmp[std::size_t(j * N + k)];
                    out[j * N + m] = c * ((m == 0 ? 1.0 : 2.0) / N);
                }
            relBound[fi] = largest > 0.0 ? maxComponent(bound) / largest : 0.0;
        }
    });
    for (const double b : relBound) maxRelativeBound_ = std::max(maxRelativeBound_, b);
    // Per field, the links on its path that no field there folds
    // (unfoldedAbove): marked by link over the path's fields, then read
    // off the path in the gather's order. Each field's list is its own, so
    // the lists are the same for any thread count.
    {
        std::vector<std::vector<std::uint32_t>> lists(elements_.size());
        tbb::enumerable_thread_specific<std::vector<std::uint8_t>> marks;
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, elements_.size(), 64),
                          [&](const auto& r) {
                              std::vector<std::uint8_t>& mark = marks.local();
                              if (mark.empty()) mark.assign(L.size(), 0);
                              for (std::size_t fi = r.begin(); fi != r.end(); ++fi) {
                                  auto setMarks = [&](std::uint8_t v) {
                                      for (int e = elements_[fi]; e >= 0; e = t.parent(e))
                                          if (field_[e] >= 0)
                                              for (const std::uint32_t l : links(e)) mark[l] = v;
                                  };
                                  setMarks(1);
                                  std::vector<std::uint32_t>& out = lists[fi];
                                  for (int e = elements_[fi]; e >= 0; e = t.parent(e)) {
                                      if (e + 1 >= int(L.offset.size())) continue;
                                      for (std::uint32_t l = L.offset[e]; l < L.offset[e + 1]; ++l)
                                          if (!mark[l]) out.push_back(l);
                                  }
                                  setMarks(0);
                              }
                          });
        unfoldedOffset_.assign(1, 0);
        for (const std::vector<std::uint32_t>& list : lists) {
            unfolded_.insert(unfolded_.end(), list.begin(), list.end());
            unfoldedOffset_.push_back(unfolded_.size());
        }
    }
    seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}


void FoldedGather::addContributions(std::uint32_t l, const Vec3* xs, std::size_t count, Vec3 n,
                                    Color* out, std::vector<double>& F) const {
    const HierarchyState& st = st_;
    const ElementTree& t = st.tree;
    const LinkSet& L = st.links;
    const int s = L.source[l];
    Color b = sourceB_.empty() ? st.B[s] : sourceB_[s];
    if (reflectedOnly_) b -= st.emission(s);
    if (maxComponent(b) <= 0.0) return;
    const bool full = L.visibility[l] == std::uint8_t(LinkVisibility::Full);
    const bool cluster = t.kind(s) == ElementTree::Kind::Cluster;
    F.resize(count);
    if (cluster) {
        for (std::size_t i = 0; i < count; ++i) {
            const Vec3 d = t.centroid(s) - xs[i];
            const double r2 = glm::dot(d, d);
            F[i] = 0.0;
            if (!(r2 > 0.0)) continue;
            const Vec3 w = d / std::sqrt(r2);
            F[i] = std::min(1.0, t.area(s) * st.clusterCosine[s] *
                                     std::max(glm::dot(n, w), 0.0) / (kPi * r2));
        }
    } else {
        std::vector<Vec3> poly;
        t.polygon(s, poly);
        lambertFormFactors(LambertSource(poly, st.frame(s).n), xs, count, n, F.data());
    }
    const double v = full ? 1.0 : (linkFractions_[l] >= 0.0 ? linkFractions_[l] : 0.5);
    Color scale(1.0);
    if (full && !cluster && !sourceB_.empty()) {
        const Color ref = reflectedOnly_ ? st.B[s] - st.emission(s) : st.B[s];
        for (int k = 0; k < 3; ++k) scale[k] = ref[k] > 0.0 ? std::max(b[k], 0.0) / ref[k] : 0.0;
    }
    for (std::size_t i = 0; i < count; ++i) {
        if (!(F[i] > 0.0)) continue;
        out[i] += (F[i] * v) * b;
        if (full && !cluster)
            out[i] += sourceMomentIrradiance(st, s, xs[i], n, st.frame(s).n, F[i], scale);
    }
}

Color FoldedGather::at(int e, Vec3 x) const {
    const std::size_t fi = std::size_t(field_[e]);
    const int N = nodes1_;
    const Vec2 q = st_.frame(e).toLocal(x);
    const Vec2 mid = 0.5 * (lo_[fi] + hi_[fi]), half = 0.5 * (hi_[fi] - lo_[fi]);
    const double xi = std::clamp((q.x - mid.x) / half.x, -1.0, 1.0);
    const double eta = std::clamp((q.y - mid.y) / half.y, -1.0, 1.0);
    double Tx[16], Ty[16];
    Tx[0] = Ty[0] = 1.0;
    if (N > 1) Tx[1] = xi, Ty[1] = eta;
    for (int j = 2; j < N; ++j) {
        Tx[j] = 2.0 * xi * Tx[j - 1] - Tx[j - 2];
        Ty[j] = 2.0 * eta * Ty[j - 1] - Ty[j - 2];
    }
    const Color* c = coef_.data() + fi * std::size_t(N) * std::size_t(N);
    Color h(0.0);
    for (int j = 0; j < N; ++j) {
        Color row(0.0);
        for (int m = 0; m < N; ++m) row += Ty[m] * c[j * N + m];
        h += Tx[j] * row;
    }
    return h;
}

Color FoldedGather::exact(int e, Vec3 x) const {
    const Vec3 n = st_.scene.patches[st_.tree.patch(e)].normal();
    Color h(0.0);
    std::vector<double> F;
    for (const std::uint32_t l : smoothLinks(e)) addContributions(l, &x, 1, n, &h, F);
    return h;
}

nlohmann::json FoldedGather::stats() const {
    return {{"fields", elements_.size()},
            {"links_foldable", linksFoldable_},
            {"links_folded", linksFolded_},
            {"links_folded_zero", zeroFolded_},
            {"links_kept_bright", keptBright_},
            {"unfolded_path_links", unfolded_.size()},
            {"nodes_per_field", nodes1_ * nodes1_},
            {"max_relative_bound", maxRelativeBound_},
            {"seconds", seconds_}};
}

}  // namespace hrad::hierarchy
