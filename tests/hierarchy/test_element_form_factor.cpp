// The link quadrature against core's Gauss quadrature and closed forms.
#include <hrad/core/form_factor.h>
#include <hrad/hierarchy/element_form_factor.h>

#include <gtest/gtest.h>

#include <vector>

using namespace hrad;
using namespace hrad::hierarchy;

namespace {

std::vector<Vec3> square(Vec3 o, Vec3 u, Vec3 v) {
    return {o, o + u, o + u + v, o + v};
}

/// Parallel, directly opposed unit squares at distance d: the closed form of
/// Cohen and Wallace 1993, table 4.1 (with X = Y = 1 / d).
double parallelSquares(double d) {
    const double x = 1.0 / d, y = 1.0 / d;
    const double a = std::sqrt(1 + x * x), b = std::sqrt(1 + y * y);
    return 2.0 / (kPi * x * y) *
           (std::log(std::sqrt((1 + x * x) * (1 + y * y) / (1 + x * x + y * y))) +
            x * b * std::atan(x / b) + y * a * std::atan(y / a) - x * std::atan(x) -
            y * std::atan(y));
}

}  // namespace

TEST(ElementFormFactor, ParallelSquaresMatchClosedForm) {
    for (double d : {0.25, 1.0, 4.0}) {
        const auto r = square({0, 0, 0}, {1, 0, 0}, {0, 1, 0});  // normal +z
        const auto s = square({0, 0, d}, {0, 1, 0}, {1, 0, 0});  // normal -z
        const ElementFormFactor f = elementFormFactor(r, {0, 0, 1}, s, {0, 0, -1}, 1e-5, 8);
        EXPECT_NEAR(f.mean, parallelSquares(d), 2e-4 * parallelSquares(d)) << "d = " << d;
        EXPECT_LE(f.lo, f.mean);
        EXPECT_GE(f.hi, f.mean);
    }
}

TEST(ElementFormFactor, PerpendicularSharedEdge) {
    // Unit squares meeting at a right angle along an edge: F = 0.200044.
    const auto r = square({0, 0, 0}, {1, 0, 0}, {0, 1, 0});  // floor, normal +z
    const auto s = square({0, 0, 0}, {0, 1, 0}, {0, 0, 1});  // wall x = 0, normal +x
    const ElementFormFactor f = elementFormFactor(r, {0, 0, 1}, s, {1, 0, 0}, 1e-5, 10);
    EXPECT_NEAR(f.mean, 0.2000438, 2e-4);
    // The corners on the shared edge take the limit (1/2 at the edge's middle, 1/4 at its ends),
    // not 0.
    EXPECT_GT(f.hi, 0.4);
}

TEST(ElementFormFactor, AgreesWithGaussQuadrature) {
    const auto r = square({0, 0, 0}, {1, 0.2, 0}, {-0.1, 0.7, 0});
    const Vec3 nr = glm::normalize(glm::cross(Vec3(1, 0.2, 0), Vec3(-0.1, 0.7, 0)));
    const std::vector<Vec3> s = {{0.3, 0.2, 1.5}, {0.2, 1.1, 1.2}, {1.4, 0.9, 1.0}};
    const Vec3 ns = glm::normalize(glm::cross(s[1] - s[0], s[2] - s[0]));
    ASSERT_LT(ns.z, 0.0);
    const double ref = polygonFormFactor(r, nr, s, 8, 1e-9);
    const ElementFormFactor f = elementFormFactor(r, nr, s, ns, 1e-5, 8);
    EXPECT_NEAR(f.mean, ref, 1e-4 * ref);
}

TEST(ElementFormFactor, LambertMatchesCore) {
    const std::vector<Vec3> s = {{0.3, 0.2, 1.5}, {0.2, 1.1, 1.2}, {1.4, 0.9, 1.0}};
    const Vec3 ns = glm::normalize(glm::cross(s[1] - s[0], s[2] - s[0]));
    for (Vec3 p : {Vec3(0.1, 0.1, 0.0), Vec3(0.5, 0.5, 1.2), Vec3(2, 2, 0.5)}) {
        const Vec3 n = glm::normalize(Vec3(0.1, 0.2, 1.0));
        EXPECT_NEAR(lambertFormFactor(p, n, s, ns), pointPolygonFormFactor(p, n, s), 1e-12);
    }
}

TEST(ElementFormFactor, ReusingTheBaseRuleChangesNothing) {
    // A quad and a triangle receiver: the finer call started from the base
    // rule's samples gives exactly what it gives on its own.
    const std::vector<Vec3> s = {{0.3, 0.2, 1.5}, {0.2, 1.1, 1.2}, {1.4, 0.9, 1.0}};
    const Vec3 ns = glm::normalize(glm::cross(s[1] - s[0], s[2] - s[0]));
    const auto quad = square({0, 0, 0}, {1, 0.2, 0}, {-0.1, 0.7, 0});
    const std::vector<Vec3> tri = {{0, 0, 0}, {1, 0.2, 0}, {-0.1, 0.7, 0}};
    for (const std::vector<Vec3>& r : {quad, tri}) {
        const Vec3 nr = glm::normalize(glm::cross(r[1] - r[0], r[2] - r[0]));
        const ElementFormFactor base = elementFormFactor(r, nr, s, ns, 1.0, 0);
        EXPECT_EQ(base.sampleCount, int(r.size()) + 1);
        const ElementFormFactor fresh = elementFormFactor(r, nr, s, ns, 1e-6, 8);
        const ElementFormFactor reused = elementFormFactor(r, nr, s, ns, 1e-6, 8, &base);
        EXPECT_EQ(reused.mean, fresh.mean);
        EXPECT_EQ(reused.lo, fresh.lo);
        EXPECT_EQ(reused.hi, fresh.hi);
        EXPECT_EQ(reused.gradient, fresh.gradient);
        EXPECT_EQ(reused.evaluations, fresh.evaluations - base.evaluations);
    }
}

TEST(ElementFormFactor, SourceCrossingTheReceiversPlaneIsClippedOnce) {
    // A floor square and a tilted square that reaches below the floor's
    // plane: only its part above the floor sends light to it. The rule
    // clips the source once; the Gauss rule of core clips it at every point.
    const auto r = square({0, 0, 0}, {1, 0, 0}, {0, 1, 0});  // normal +z
    const std::vector<Vec3> s = {{1.2, 0.0, 0.8}, {1.2, 1.0, 0.8}, {1.5, 1.0, -0.4}, {1.5, 0.0, -0.4}};
    const Vec3 ns = glm::normalize(glm::cross(s[1] - s[0], s[2] - s[0]));
    ASSERT_LT(ns.x, 0.0);  // facing the floor square
    const double ref = polygonFormFactor(r, {0, 0, 1}, s, 8, 1e-9);
    const ElementFormFactor f = elementFormFactor(r, {0, 0, 1}, s, ns, 1e-6, 8);
    EXPECT_GT(ref, 0.01);
    EXPECT_NEAR(f.mean, ref, 1e-5 * ref);
    EXPECT_LE(std::abs(f.mean - ref), f.error + 1e-9 * ref);
    // A point's own factor, as the kernel clips it, matches the clipped one.
    const Vec3 x(0.5, 0.5, 0.0);
    double fx = 0.0;
    elementFormFactor(r, {0, 0, 1}, s, ns, 1.0, 0, nullptr, {&x, 1}, &fx);
    EXPECT_NEAR(fx, pointPolygonFormFactor(x, {0, 0, 1}, s), 1e-12);
}
