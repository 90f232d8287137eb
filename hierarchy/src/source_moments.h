// Internal: what a point gathers from a source whose radiosity varies over
// it, beyond F times the source's mean radiosity. With the point kernel
// k(y) = cos_x cos_y / (pi r^2) expanded about the source's centroid c,
//   int_s k B dA = A_s (k(c) + grad k(c) . (y - c)) (B_mean + (B - B_mean))
//                ~ F B_mean + A_s grad k(c) . M,
// where M = (1/A_s) int_s (B - B_mean)(y - c) dA is the first moment that
// the linear push keeps per element (coefB = Mu, Mv; bases/linear_push_basis.h):
// the source side of a linear Galerkin coupling (Zatz 1993). A Galerkin
// basis has it from its coefficients b_j: M = sum_j b_j mu_j, with mu_j the
// first moments of its functions (HierarchyState::basisMoment). Without it a
// final gather from a source brighter where the point sees it best (the
// middle of a floor lit from above, as seen from the ceiling) misses that
// covariance, and every face comes out too dark (issue 12).
#pragma once

#include <hrad/hierarchy/hierarchy_state.h>

#include <algorithm>

namespace hrad::hierarchy {

/// Source s's first moments of radiosity about its centroid, in its frame
/// (m[0] along u, m[1] along v): the linear push keeps them in coefB, a
/// Galerkin basis its coefficients times the basis's moments; false, with
/// no moments, for the constant basis.
inline bool firstMoments(const HierarchyState& st, int s, Color m[2]) {
    const bool galerkin = st.opts.basis != ElementBasis::Constant;
    if (!galerkin && !st.opts.linearPush) return false;
    m[0] = m[1] = Color(0.0);
    if (galerkin) {
        const int nc = st.coefSize;
        const Vec2* mu = st.basisMoment.data() + std::size_t(s) * std::size_t(nc);
        const Color* b = st.bCoef(s);
        for (int j = 0; j < nc; ++j) {
            m[0] += mu[j].x * b[j];
            m[1] += mu[j].y * b[j];
        }
    } else {
        m[0] = st.bCoef(s)[0];
        m[1] = st.bCoef(s)[1];
    }
    return true;
}

/// The first-moment term A_s grad k(c) . M of source element `s` as seen
/// from point x (unit normal n), where x sees it at point factor F; `sn` is
/// the source's normal, turned towards x here (a two-sided source). Each
/// channel is clamped so that F B + term stays within F [B_min, B_max] of
/// the source, a bound the expansion cannot break however near x lies.
///
/// `scale`: where the gather takes another mean b for the source than the
/// solve's B (HierarchicalSolver::gatherAt's `sourceB`, the final gather's
/// second pass), the source is taken as the solve's radiosity scaled to that
/// mean, channel by channel: scale = b / B, which scales the moments and
/// the range alike, so that F b + term stays within F scale [B_min, B_max],
/// never below zero. Without it the solve's moments and range go with a
/// mean they do not belong to: a source the first pass found five times
/// darker than the solve kept the solve's (negative) term, and its receiver
/// gathered negative irradiance.
inline Color sourceMomentIrradiance(const HierarchyState& st, int s, Vec3 x, Vec3 n, Vec3 sn,
                                    double F, Color scale = Color(1.0)) {
    Color m[2];
    if (!firstMoments(st, s, m)) return Color(0.0);
    const Frame& f = st.frame(s);
    const Vec3 d = f.toWorld(st.local[s]) - x;
    const double r2 = glm::dot(d, d);
    if (!(r2 > 0.0)) return Color(0.0);
    if (glm::dot(sn, d) > 0.0) sn = -sn;
    const double a = glm::dot(n, d), b = -glm::dot(sn, d);
    // grad_y of a b / (pi r^4) with a = n . d, b = -sn . d, d = y - x.
    const Vec3 g = (b * n - a * sn) / (kPi * r2 * r2) - (4.0 * a * b / (kPi * r2 * r2 * r2)) * d;
    const double A = st.tree.area(s);
    Color term = (A * glm::dot(g, f.u)) * m[0] + (A * glm::dot(g, f.v)) * m[1];
    const Color& B = st.B[s];
    for (int c = 0; c < 3; ++c)
        term[c] = scale[c] * std::clamp(term[c], F * (st.Bmin[s][c] - B[c]),
                                        F * (st.Bmax[s][c] - B[c]));
    return term;
}

}  // namespace hrad::hierarchy
