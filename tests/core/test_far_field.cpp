// The far-field form of Lambert's factor (far_field.h) against Lambert's
// sum in long double: its error within its bound on random seeded
// configurations, refused behind the source, across or touching the
// receiver's plane and near the source, and of the order it claims.
#include <hrad/core/far_field.h>
#include <hrad/core/lambert_kernel.h>
#include <hrad/core/sampling.h>

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace hrad {
namespace {

using Poly = std::vector<Vec3>;

Vec3 randomUnit(Rng& rng) {
    for (;;) {
        const Vec3 v(2 * rng.uniform() - 1, 2 * rng.uniform() - 1, 2 * rng.uniform() - 1);
        const double l2 = glm::dot(v, v);
        if (l2 > 1e-4 && l2 <= 1.0) return v / std::sqrt(l2);
    }
}

/// A frame (t, b) of the plane with unit normal a.
void frame(Vec3 a, Vec3& t, Vec3& b) {
    t = glm::normalize(glm::cross(a, std::abs(a.x) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0)));
    b = glm::cross(a, t);
}

/// A random convex polygon about the origin, counter-clockwise about its
/// unit normal `a`: an irregular k-gon on a circle of radius 1 (k >= 3), or
/// for k = 0 a random parallelogram.
Poly randomPolygon(Rng& rng, int k, Vec3 a) {
    Vec3 t, b;
    frame(a, t, b);
    Poly p;
    if (k == 0) {
        const double th = 2 * kPi * rng.uniform(), sk = 0.3 + 1.2 * rng.uniform();
        const Vec3 e1 = (0.3 + rng.uniform()) * (std::cos(th) * t + std::sin(th) * b);
        const Vec3 e2 = (0.3 + rng.uniform()) * (std::cos(th + sk) * t + std::sin(th + sk) * b);
        p = {-0.5 * e1 - 0.5 * e2, 0.5 * e1 - 0.5 * e2, 0.5 * e1 + 0.5 * e2, -0.5 * e1 + 0.5 * e2};
        return p;
    }
    for (int i = 0; i < k; ++i) {
        const double ang = 2 * kPi * (i + 0.8 * rng.uniform()) / k;
        p.push_back(std::cos(ang) * t + std::sin(ang) * b);
    }
    return p;
}

/// Lambert's sum in long double for a point that sees the whole polygon:
/// the value and the sum of the terms' magnitudes (its rounding scale).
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
    return {double(-sum / (2 * L(kPi))), double(mag / (2 * L(kPi)))};
}

struct Config {
    Poly poly;
    Vec3 ns, p, n;
};

/// A random source (scaled by 10^[-1, 1], moved off the origin), a point
/// at sigma = rho / r log-uniform in [sigmaLo, 0.4], in a random direction,
/// and a random receiver normal.
Config randomConfig(Rng& rng, double sigmaLo) {
    Config c;
    c.ns = randomUnit(rng);
    const int kinds[5] = {0, 3, 4, 5, 6};
    c.poly = randomPolygon(rng, kinds[int(rng.uniform() * 5) % 5], c.ns);
    const double scale = std::pow(10.0, 2 * rng.uniform() - 1);
    const Vec3 shift = 3.0 * randomUnit(rng);
    for (Vec3& v : c.poly) v = scale * v + shift;
    const FarFieldSource s(c.poly, c.ns);
    const double sigma = sigmaLo * std::pow(0.4 / sigmaLo, rng.uniform());
    c.p = s.centroid + (s.radius / sigma) * randomUnit(rng);
    c.n = randomUnit(rng);
    return c;
}

TEST(FarField, SecondMomentsOfASquare) {
    // Unit square: area 1, centroid (0.5, 0.5, 0), J = diag(1/12, 1/12, 0),
    // radius sqrt(1/2), m2 = (1/6) / (1/2) = 1/3, centrally symmetric.
    const Poly sq = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    const FarFieldSource s(sq, Vec3(0, 0, 1));
    ASSERT_TRUE(s.valid);
    EXPECT_NEAR(s.area, 1.0, 1e-15);
    EXPECT_NEAR(glm::length(s.centroid - Vec3(0.5, 0.5, 0)), 0.0, 1e-15);
    EXPECT_NEAR(s.J[0], 1.0 / 12, 1e-15);
    EXPECT_NEAR(s.J[1], 1.0 / 12, 1e-15);
    EXPECT_NEAR(s.J[2], 0.0, 1e-15);
    EXPECT_NEAR(s.J[3], 0.0, 1e-15);
    EXPECT_NEAR(s.radius, std::sqrt(0.5), 1e-15);
    EXPECT_NEAR(s.m2, 1.0 / 3, 1e-15);
    EXPECT_EQ(s.order, 4);
    // A triangle is not centrally symmetric.
    const Poly tri = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    EXPECT_EQ(FarFieldSource(tri, Vec3(0, 0, 1)).order, 3);
}

TEST(FarField, ErrorWithinItsBoundOnRandomConfigurations) {
    Rng rng(0xfa7f1e1dULL);
    int applicable = 0, tight = 0, pointFormOnly = 0;
    double worst = 0.0;
    for (int it = 0; it < 40000; ++it) {
        const Config c = randomConfig(rng, 0.003);
        const FarFieldSource s(c.poly, c.ns);
        ASSERT_TRUE(s.valid);
        const FarFieldEstimate e = farFieldEstimate(s, c.p, c.n);
        // Where it applies, the point is in front of the source and the
        // whole source in front of the point's tangent plane.
        bool front = glm::dot(c.p - s.centroid, c.ns) > 0.0;
        for (const Vec3& v : c.poly) front = front && glm::dot(v - c.p, c.n) > 0.0;
        if (!front) {
            EXPECT_FALSE(e.applicable) << "iteration " << it;
            continue;
        }
        if (!e.applicable) continue;
        ++applicable;
        const auto [F, mag] = lambertLong(c.p, c.n, c.poly);
        ASSERT_GT(F, 0.0);
        const double err = std::abs(e.value - F);
        const double allowed = e.bound * F + 1e-15 * mag;
        EXPECT_LE(err, allowed) << "iteration " << it << ": F " << F << ", far field " << e.value
                                << ", bound " << e.bound;
        worst = std::max(worst, err / allowed);
        if (err > 0.01 * allowed) ++tight;
        // The cheap test before a source is prepared never refuses a point
        // the form takes.
        for (const double tol : {1e-2, 1e-3, 1e-4}) {
            if (e.bound <= tol) {
                EXPECT_TRUE(farFieldMayApply(c.poly, &c.p, 1, tol)) << it;
            }
        }
        // The correction is worth having: the point form alone errs more
        // than the corrected form's bound on many configurations.
        const double F0 = s.area * glm::dot(c.n, s.centroid - c.p) *
                          glm::dot(c.ns, c.p - s.centroid) /
                          (kPi * std::pow(glm::length(s.centroid - c.p), 4));
        if (std::abs(F0 - F) > e.bound * F) ++pointFormOnly;
    }
    RecordProperty("worst_error_over_bound", std::to_string(worst));
    std::printf("far field: %d applicable, worst error / bound %.3g, %d within 100x of it, "
                "%d where the point form alone errs beyond the bound\n",
                applicable, worst, tight, pointFormOnly);
    // Enough configurations were tested, and the bound is not vacuous.
    EXPECT_GT(applicable, 7000);
    EXPECT_GT(tight, 100);
    EXPECT_GT(pointFormOnly, applicable / 2);
}

TEST(FarField, BatchTakesItWhereItsBoundIsWithinTheTolerance) {
    // formFactorsWithFarField: the far field at a point where its bound is
    // within the tolerance, Lambert's kernel (bit for bit) elsewhere; with
    // tolerance 0, the kernel everywhere.
    Rng rng(17);
    for (int it = 0; it < 200; ++it) {
        const Config c0 = randomConfig(rng, 0.01);
        std::vector<Vec3> pts;
        const FarFieldSource s(c0.poly, c0.ns);
        for (int j = 0; j < 100; ++j) {
            const double sigma = 0.01 * std::pow(40.0, rng.uniform());
            pts.push_back(s.centroid + (s.radius / sigma) * randomUnit(rng));
        }
        const LambertSource src(c0.poly, c0.ns);
        for (const double tol : {0.0, 1e-4, 1e-2}) {
            std::vector<double> got(pts.size()), lambert(pts.size());
            const std::size_t taken =
                formFactorsWithFarField(src, s, tol, pts.data(), pts.size(), c0.n, got.data());
            lambertFormFactors(src, pts.data(), pts.size(), c0.n, lambert.data());
            std::size_t far = 0;
            for (std::size_t j = 0; j < pts.size(); ++j) {
                double F = 0.0;
                if (tol > 0.0 && farFieldFormFactor(s, pts[j], c0.n, tol, F)) {
                    EXPECT_EQ(got[j], F);
                    ++far;
                } else {
                    EXPECT_EQ(got[j], lambert[j]);
                }
            }
            EXPECT_EQ(taken, far);
        }
    }
}

TEST(FarField, RefusesBehindNearAndCrossingSources) {
    const Poly sq = {{-0.5, -0.5, 0}, {0.5, -0.5, 0}, {0.5, 0.5, 0}, {-0.5, 0.5, 0}};
    const FarFieldSource s(sq, Vec3(0, 0, 1));
    // Far, in front, facing: applies, tightly.
    const FarFieldEstimate far = farFieldEstimate(s, Vec3(0, 0, 20), Vec3(0, 0, -1));
    ASSERT_TRUE(far.applicable);
    EXPECT_LT(far.bound, 1e-4);
    // Behind the source's plane (one-sided: the exact factor is 0).
    EXPECT_FALSE(farFieldEstimate(s, Vec3(0, 0, -20), Vec3(0, 0, 1)).applicable);
    // In the source's plane.
    EXPECT_FALSE(farFieldEstimate(s, Vec3(20, 0, 0), Vec3(-1, 0, 0)).applicable);
    // The source crosses the receiver's tangent plane (the plane x = 0,
    // through the source's middle, of a receiver above the source).
    EXPECT_FALSE(farFieldEstimate(s, Vec3(0, 20, 5), Vec3(1, 0, 0)).applicable);
    EXPECT_FALSE(farFieldEstimate(s, Vec3(0.2, 20, 5), Vec3(-1, 0, 0)).applicable);
    // The receiver's plane x = 0.5 holds an edge of the source.
    EXPECT_FALSE(farFieldEstimate(s, Vec3(0.5, 20, 5), Vec3(-1, 0, 0)).applicable);
    // Far enough in front of that plane (beyond the source's radius from
    // its centroid): applies.
    EXPECT_TRUE(farFieldEstimate(s, Vec3(0.8, 20, 5), Vec3(-1, 0, 0)).applicable);
    // Near: sigma = rho / r beyond 0.35, or the bound beyond 1.
    EXPECT_FALSE(farFieldEstimate(s, Vec3(0, 0, 1.9), Vec3(0, 0, -1)).applicable);
    EXPECT_FALSE(farFieldEstimate(s, Vec3(0, 0, 2.1), Vec3(0, 0, -1)).applicable);
    const FarFieldEstimate mid = farFieldEstimate(s, Vec3(0, 0, 4), Vec3(0, 0, -1));
    EXPECT_TRUE(mid.applicable);
    EXPECT_LT(mid.bound, 0.05);
    // The threshold: the form is taken only within the tolerance asked for.
    double F = -1.0;
    EXPECT_TRUE(farFieldFormFactor(s, Vec3(0, 0, 20), Vec3(0, 0, -1), 1e-4, F));
    EXPECT_GT(F, 0.0);
    F = -1.0;
    EXPECT_FALSE(farFieldFormFactor(s, Vec3(0, 0, 20), Vec3(0, 0, -1), 0.1 * far.bound, F));
    EXPECT_EQ(F, -1.0);
    EXPECT_FALSE(farFieldFormFactor(s, Vec3(0, 0, 3), Vec3(0, 0, -1), 1e-4, F));
    // A degenerate polygon has no far field.
    const Poly line = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}};
    EXPECT_FALSE(FarFieldSource(line, Vec3(0, 0, 1)).valid);
}

TEST(FarField, ErrorFallsAtTheOrderOfTheBound) {
    // A parallelogram errs at fourth order in rho / r, a triangle at third:
    // halving sigma divides the error by about 16 and 8.
    const Vec3 ns(0, 0, 1);
    const Poly par = {{0, 0, 0}, {1, 0.2, 0}, {1.3, 1.1, 0}, {0.3, 0.9, 0}};
    const Poly tri = {{0, 0, 0}, {1, 0.1, 0}, {0.2, 0.8, 0}};
    const Vec3 dir = glm::normalize(Vec3(0.4, -0.3, 1.0));
    const Vec3 n = glm::normalize(Vec3(-0.2, 0.5, -1.0));
    for (const auto& [poly, order] : {std::pair{par, 4}, std::pair{tri, 3}}) {
        const FarFieldSource s(poly, ns);
        ASSERT_EQ(s.order, order);
        double prev = 0.0;
        for (double sigma : {0.04, 0.02, 0.01}) {
            const Vec3 p = s.centroid + (s.radius / sigma) * dir;
            const FarFieldEstimate e = farFieldEstimate(s, p, n);
            ASSERT_TRUE(e.applicable);
            const double err = std::abs(e.value - lambertLong(p, n, poly).first) /
                               lambertLong(p, n, poly).first;
            if (prev > 0.0) {
                EXPECT_GT(prev / err, 0.7 * std::pow(2.0, order)) << "order " << order;
                EXPECT_LT(prev / err, 1.4 * std::pow(2.0, order)) << "order " << order;
            }
            prev = err;
        }
    }
}

}  // namespace
}  // namespace hrad
