// Lambert's SIMD kernel against the reference form pointPolygonFormFactor
// (which normalises the edge rays and uses the library's atan2): equal up to
// double rounding at random placements, bit-identical whatever the lane
// width or batch, and exact on Howell's catalogue (B-3).
#include <hrad/core/form_factor.h>
#include <hrad/core/lambert_kernel.h>
#include <hrad/core/polygon.h>
#include <hrad/core/sampling.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <vector>

namespace hrad {
namespace {

using Poly = std::vector<Vec3>;

/// A random convex polygon of `k` vertices (an irregular k-gon on a circle,
/// tilted), centred at c with radius r, counter-clockwise about its normal.
Poly randomPolygon(Rng& rng, int k, Vec3 c, double r) {
    const Vec3 a =
        glm::normalize(Vec3(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5));
    const Vec3 t =
        glm::normalize(glm::cross(a, std::abs(a.x) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0)));
    const Vec3 b = glm::cross(a, t);
    std::vector<double> ang(k);
    for (int i = 0; i < k; ++i) ang[i] = 2 * kPi * (i + 0.8 * rng.uniform()) / k;
    Poly p;
    for (int i = 0; i < k; ++i) p.push_back(c + r * (std::cos(ang[i]) * t + std::sin(ang[i]) * b));
    return p;
}

/// Lambert's sum in long double, for points that see the whole polygon
/// (no clipping): the value and the sum of the terms' magnitudes.
std::pair<double, double> lambertLong(Vec3 p, Vec3 n, const Poly& poly) {
    using L = long double;
    L sum = 0, mag = 0;
    for (std::size_t i = 0; i < poly.size(); ++i) {
        const Vec3 a3 = poly[i], b3 = poly[(i + 1) % poly.size()];
        const L ax = L(a3.x) - p.x, ay = L(a3.y) - p.y, az = L(a3.z) - p.z;
        const L ex = L(b3.x) - a3.x, ey = L(b3.y) - a3.y, ez = L(b3.z) - a3.z;
        const L cx = ay * ez - az * ey, cy = az * ex - ax * ez, cz = ax * ey - ay * ex;
        const L s = std::sqrt(cx * cx + cy * cy + cz * cz);
        const L d = ax * (ax + ex) + ay * (ay + ey) + az * (az + ez);
        if (s > 0) {
            const L t = std::atan2(s, d) * (n.x * cx + n.y * cy + n.z * cz) / s;
            sum += t;
            mag += std::abs(t);
        }
    }
    return {double(std::max(L(0), -sum / (2 * L(kPi)))), double(mag / (2 * L(kPi)))};
}

double reference(Vec3 p, Vec3 n, const Poly& poly) {
    return pointPolygonFormFactor(p, n, poly, glm::normalize(newellNormal(poly)), false);
}

TEST(LambertKernel, MatchesTheReferenceFormToRounding) {
    // Sources near (touching distance) to far (10^4 radii), points in front,
    // behind and beside, receivers facing any way: |kernel - reference| is
    // double rounding of a sum of k terms of size up to pi, cancelling to F.
    Rng rng(11);
    int compared = 0, clipped = 0, positive = 0;
    double worst = 0.0;
    for (int trial = 0; trial < 4000; ++trial) {
        const int k = 3 + trial % 6;
        const Poly poly = randomPolygon(rng, k, Vec3(0.0), 1.0);
        const Vec3 sn = glm::normalize(newellNormal(poly));
        const LambertSource src(poly, sn);
        const double dist = std::pow(10.0, -3.0 + 7.0 * rng.uniform());
        std::vector<Vec3> pts;
        for (int i = 0; i < 13; ++i) {
            const Vec3 d = glm::normalize(
                Vec3(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5) + 0.7 * sn);
            pts.push_back(dist * d + 0.5 * Vec3(rng.uniform(), rng.uniform(), 0.0));
        }
        const Vec3 n =
            glm::normalize(Vec3(rng.uniform() - 0.5, rng.uniform() - 0.5, rng.uniform() - 0.5));
        std::vector<double> f(pts.size());
        lambertFormFactors(src, pts.data(), pts.size(), n, f.data());
        for (std::size_t i = 0; i < pts.size(); ++i) {
            const double r = reference(pts[i], n, poly);
            double hmin = kInf, hmax = -kInf;
            for (const Vec3& v : poly) {
                hmin = std::min(hmin, glm::dot(v - pts[i], n));
                hmax = std::max(hmax, glm::dot(v - pts[i], n));
            }
            const bool cut = hmin < 0.0 && hmax > 0.0 && r > 0.0;
            if (cut || !(glm::dot(pts[i] - poly[0], sn) > 0.0) || hmax <= 0.0) {
                // Clipped (the reference form itself) or nothing to see.
                EXPECT_NEAR(f[i], r, 1e-12 * r) << "trial " << trial << " point " << i;
            } else {
                // Against long double: a few ulp of the terms' magnitudes
                // (the rounding of each edge's term, about dist^-1 for a
                // far source), whatever the cancellation to F.
                const auto [exact, mag] = lambertLong(pts[i], n, poly);
                EXPECT_NEAR(f[i], exact, 3e-15 * mag) << "trial " << trial << " point " << i;
                // The reference form cancels in R_i x R_i+1 for a far source:
                // its error grows with the distance.
                EXPECT_NEAR(r, exact, 2e-15 * mag * std::max(1.0, dist));
                worst = std::max(worst, std::abs(f[i] - exact) / std::max(mag, 1e-300));
            }
            ++compared;
            positive += r > 0.0;
            clipped += cut;
        }
    }
    // The placements reach every branch: facing, behind, and cut by the
    // receiver's tangent plane.
    EXPECT_GT(positive, compared / 4);
    EXPECT_GT(clipped, compared / 20);
    std::printf(
        "[ lambert kernel ] %d points, %d positive, %d clipped, worst error %.2e of the terms' "
        "sum\n",
        compared, positive, clipped, worst);
}

TEST(LambertKernel, SameBitsWhateverTheLaneWidthOrBatch) {
    Rng rng(5);
    for (int trial = 0; trial < 200; ++trial) {
        const Poly poly = randomPolygon(rng, 3 + trial % 5, Vec3(0.0), 1.0);
        const LambertSource src(poly, glm::normalize(newellNormal(poly)));
        std::vector<Vec3> pts;
        for (int i = 0; i < 37; ++i)
            pts.push_back(
                Vec3(4 * rng.uniform() - 2, 4 * rng.uniform() - 2, 4 * rng.uniform() - 2));
        const Vec3 n = glm::normalize(Vec3(rng.uniform() - 0.5, rng.uniform() - 0.5, 1.0));
        std::vector<double> wide(pts.size()), sse(pts.size()), edges(pts.size()),
            sseEdges(pts.size());
        detail::lambertFormFactorsWith(0, src, pts.data(), pts.size(), n, wide.data());
        detail::lambertFormFactorsWith(1, src, pts.data(), pts.size(), n, sse.data());
        detail::lambertFormFactorsWith(2, src, pts.data(), pts.size(), n, edges.data());
        detail::lambertFormFactorsWith(3, src, pts.data(), pts.size(), n, sseEdges.data());
        for (std::size_t i = 0; i < pts.size(); ++i) {
            const double one = lambertFormFactor(src, pts[i], n);
            EXPECT_EQ(std::memcmp(&wide[i], &sse[i], sizeof(double)), 0) << lambertKernelArch();
            EXPECT_EQ(std::memcmp(&wide[i], &one, sizeof(double)), 0) << i;
            EXPECT_EQ(std::memcmp(&wide[i], &edges[i], sizeof(double)), 0) << i;
            EXPECT_EQ(std::memcmp(&wide[i], &sseEdges[i], sizeof(double)), 0) << i;
        }
        // Batches of every size up to the interleaved pair and past it.
        for (std::size_t m = 1; m <= 11; ++m) {
            std::vector<double> part(m);
            lambertFormFactors(src, pts.data() + 3, m, n, part.data());
            for (std::size_t i = 0; i < m; ++i)
                EXPECT_EQ(std::memcmp(&part[i], &wide[3 + i], sizeof(double)), 0) << m;
        }
    }
}

TEST(LambertKernel, HowellElementBelowSquare) {
    // Howell B-3: an element below the corner of a unit square at distance 1
    // sees 0.138532 (six digits); below its centre 0.239456.
    const Poly down = {{0, 0, 1}, {0, 1, 1}, {1, 1, 1}, {1, 0, 1}};
    const LambertSource src(down, Vec3(0, 0, -1));
    EXPECT_NEAR(lambertFormFactor(src, Vec3(0, 0, 0), Vec3(0, 0, 1)), 0.138532, 5e-7);
    EXPECT_NEAR(lambertFormFactor(src, Vec3(0.5, 0.5, 0), Vec3(0, 0, 1)), 0.239456, 5e-7);
    // Behind the one-sided source: nothing.
    EXPECT_EQ(lambertFormFactor(src, Vec3(0.5, 0.5, 2), Vec3(0, 0, -1)), 0.0);
}

TEST(LambertKernel, FiniteAtASharedEdge) {
    // A receiver point at distance y from the edge a perpendicular unit
    // source stands on sees 1/2 as y -> 0 (the vertices in its tangent plane
    // need no clipping).
    const Poly wall = {{0, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 0, 0}};
    const LambertSource src(wall, Vec3(0, 1, 0));
    for (double y : {1e-3, 1e-6, 1e-9}) {
        const double f = lambertFormFactor(src, Vec3(0.5, y, 0), Vec3(0, 0, 1));
        EXPECT_NEAR(f, 0.5, 2 * y + 1e-9) << "y = " << y;
        EXPECT_NEAR(f, reference(Vec3(0.5, y, 0), Vec3(0, 0, 1), wall), 1e-12);
    }
}

TEST(LambertKernel, PolygonsBeyondTheLanesUseTheReferenceForm) {
    Rng rng(3);
    const Poly poly = randomPolygon(rng, LambertSource::kMaxVertices + 4, Vec3(0, 0, 0), 1.0);
    const Vec3 sn = glm::normalize(newellNormal(poly));
    const LambertSource src(poly, sn);
    const Vec3 p = 2.0 * sn, n = -sn;
    EXPECT_EQ(lambertFormFactor(src, p, n), reference(p, n, poly));
    EXPECT_GT(lambertFormFactor(src, p, n), 0.0);
}

}  // namespace
}  // namespace hrad
