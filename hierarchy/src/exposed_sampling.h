// Shadow-ray points on the exposed part of an element that holds hidden
// area (HierarchyState::exposedArea): the floor under a solid resting on it.
// A link's visible fraction is then the exposed parts' visibility times
// their exact area fractions, not a ray count over the hidden part too.
#pragma once

#include <hrad/core/sampling.h>
#include <hrad/hierarchy/hierarchy_state.h>

#include <algorithm>
#include <span>
#include <vector>

namespace hrad::hierarchy {

/// The cumulative areas of convex polygon `poly`'s fan triangles about its
/// first vertex, divided by the whole: the CDF fanPoint reads.
inline void fanCdf(std::span<const Vec3> poly, std::vector<double>& cdf) {
    cdf.clear();
    double acc = 0.0;
    for (std::size_t v = 1; v + 1 < poly.size(); ++v) {
        acc += glm::length(glm::cross(poly[v] - poly[0], poly[v + 1] - poly[0]));
        cdf.push_back(acc);
    }
    for (double& c : cdf) c /= acc;
}

/// The point of `poly` at (u1, u2) in the unit square, uniform by area: u1
/// chooses the fan triangle by `cdf` (fanCdf) and, rescaled to it, the
/// distance from the first vertex; u2 the place across.
inline Vec3 fanPoint(std::span<const Vec3> poly, const std::vector<double>& cdf, double u1,
                     double u2) {
    std::size_t t = std::lower_bound(cdf.begin(), cdf.end(), u1) - cdf.begin();
    t = std::min(t, cdf.size() - 1);
    const double lo = t ? cdf[t - 1] : 0.0, hi = cdf[t];
    const double s = hi > lo ? (u1 - lo) / (hi - lo) : 0.5;
    const double r = std::sqrt(std::clamp(s, 0.0, 1.0));
    return (1.0 - r) * poly[0] + r * (1.0 - u2) * poly[t + 1] + r * u2 * poly[t + 2];
}

/// n stratified, jittered points uniform by area over the exposed leaves
/// below element e (st.holdsHidden(e), so st.exposedArea[e] > 0): a k x m
/// grid on the unit square whose first coordinate descends the tree,
/// choosing each child by its share of the exposed area, down to an
/// element with no hidden area, on whose polygon the rest of it and the
/// second coordinate place the point by area-weighted fan triangles.
/// `poly` and `cdf` are scratch.
inline void exposedPoints(const HierarchyState& st, int e, int n, Rng& rng,
                          std::vector<Vec3>& poly, std::vector<double>& cdf,
                          std::vector<Vec3>& out) {
    const ElementTree& t = st.tree;
    int k = int(std::sqrt(double(n)));
    while (n % k) --k;
    const int m = n / k;
    out.clear();
    for (int i = 0; i < k; ++i)
        for (int j = 0; j < m; ++j) {
            double u1 = (i + rng.uniform()) / k;
            const double u2 = (j + rng.uniform()) / m;
            int a = e;
            while (st.holdsHidden(a)) {
                // The child whose slice of the exposed area holds u1, and
                // u1 rescaled to that slice.
                const double target = u1 * st.exposedArea[std::size_t(a)];
                double before = 0.0;
                int chosen = -1;
                double chosenBefore = 0.0;
                for (int c = t.firstChild(a); c < t.firstChild(a) + t.childCount(a); ++c) {
                    const double x = st.exposedArea[std::size_t(c)];
                    if (!(x > 0.0)) continue;
                    chosen = c;
                    chosenBefore = before;
                    if (target < before + x) break;
                    before += x;
                }
                const double x = st.exposedArea[std::size_t(chosen)];
                u1 = std::clamp((target - chosenBefore) / x, 0.0, 1.0);
                a = chosen;
            }
            t.polygon(a, poly);
            fanCdf(poly, cdf);
            out.push_back(fanPoint(poly, cdf, u1, u2));
        }
}

}  // namespace hrad::hierarchy
