// A converged reference for the link quadrature: the area-averaged
// unoccluded factor of Lambert's point formula over a convex receiver, the
// receiver cut into triangles, each integrated by the degree-5 seven-point
// rule of Radon (1948) on three uniform levels (five where the source
// pierces the receiver's plane) and then adaptively to 1e-9
// of `scale` (the link's factor). Independent of the hierarchy's own rule.
#pragma once

#include <hrad/core/lambert_kernel.h>
#include <hrad/core/math.h>
#include <hrad/core/polygon.h>

#include <algorithm>
#include <cmath>
#include <span>
#include <vector>

namespace hrad::test {

/// Radon's seven-point rule on a triangle, exact for quintics.
inline double radon(const LambertSource& src, Vec3 nr, Vec3 a, Vec3 b, Vec3 c) {
    static const double s15 = std::sqrt(15.0);
    const double a1 = (6.0 - s15) / 21.0, b1 = (9.0 + 2.0 * s15) / 21.0;
    const double a2 = (6.0 + s15) / 21.0, b2 = (9.0 - 2.0 * s15) / 21.0;
    const double w0 = 9.0 / 40.0, w1 = (155.0 - s15) / 1200.0, w2 = (155.0 + s15) / 1200.0;
    const Vec3 p[7] = {(a + b + c) / 3.0,          a1 * a + a1 * b + b1 * c,
                       a1 * a + b1 * b + a1 * c,   b1 * a + a1 * b + a1 * c,
                       a2 * a + a2 * b + b2 * c,   a2 * a + b2 * b + a2 * c,
                       b2 * a + a2 * b + a2 * c};
    double f[7];
    lambertFormFactors(src, p, 7, nr, f);
    const double area = 0.5 * glm::length(glm::cross(b - a, c - a));
    return area * (w0 * f[0] + w1 * (f[1] + f[2] + f[3]) + w2 * (f[4] + f[5] + f[6]));
}

inline double refTri(const LambertSource& src, Vec3 nr, Vec3 a, Vec3 b, Vec3 c, double est,
                     double tol, int depth, int minDepth) {
    const Vec3 ab = 0.5 * (a + b), bc = 0.5 * (b + c), ca = 0.5 * (c + a);
    const Vec3 k[4][3] = {{a, ab, ca}, {ab, b, bc}, {ca, bc, c}, {ab, bc, ca}};
    double e[4], sum = 0.0;
    for (int i = 0; i < 4; ++i) sum += e[i] = radon(src, nr, k[i][0], k[i][1], k[i][2]);
    if (depth >= minDepth && (std::abs(sum - est) <= tol || depth >= 11)) return sum;
    double t = 0.0;
    for (int i = 0; i < 4; ++i)
        t += refTri(src, nr, k[i][0], k[i][1], k[i][2], e[i], 0.5 * tol, depth + 1, minDepth);
    return t;
}

/// The area-averaged unoccluded factor from convex receiver r to source s.
/// Three uniform levels first; five where s pierces r's plane, as at an
/// interpenetration: F then jumps along the line where the planes meet,
/// and two levels of cells across that line can agree by chance (with
/// three, a furnished-room link's reference was 0.27% off). Where s's
/// plane crosses r, over r's part in front of it alone: F is 0 behind
/// that plane and kinks along the line, where levels can agree by chance
/// too (a receiver whose front part is a sliver at a corner came out 0).
inline double reference(std::span<const Vec3> r, Vec3 nr, std::span<const Vec3> s, Vec3 ns,
                        double scale) {
    const LambertSource src(s, ns);
    double whole = 0.0;
    for (std::size_t i = 1; i + 1 < r.size(); ++i)
        whole += 0.5 * glm::length(glm::cross(r[i] - r[0], r[i + 1] - r[0]));
    std::vector<Vec3> front;
    {
        double lo = 0.0, hi = 0.0, extent = 0.0;
        for (const Vec3& v : r) {
            lo = std::min(lo, glm::dot(v - s[0], ns));
            hi = std::max(hi, glm::dot(v - s[0], ns));
            extent = std::max(extent, glm::length(v - r[0]));
        }
        if (lo < -1e-9 * extent && hi > 1e-9 * extent) {
            front = clipToHalfSpace(r, s[0], ns);
            if (front.size() < 3) return 0.0;
            r = front;
        }
    }
    double hmin = 0.0, hmax = 0.0;
    for (const Vec3& v : s) {
        hmin = std::min(hmin, glm::dot(v - r[0], nr));
        hmax = std::max(hmax, glm::dot(v - r[0], nr));
    }
    double size = 0.0;
    for (const Vec3& v : s) size = std::max(size, glm::length(v - s[0]));
    const int minDepth = hmin < -1e-9 * size && hmax > 1e-9 * size ? 5 : 3;
    double total = 0.0;
    for (std::size_t i = 1; i + 1 < r.size(); ++i) {
        const double est = radon(src, nr, r[0], r[i], r[i + 1]);
        total += refTri(src, nr, r[0], r[i], r[i + 1], est, 1e-9 * scale, 0, minDepth);
    }
    return total / whole;
}

}  // namespace hrad::test
