// Form-factor kernels against the closed forms of Howell's catalogue
// (J. R. Howell, A Catalog of Radiation Heat Transfer Configuration
// Factors, cases B-3, C-11, C-14, C-41), reciprocity, closed-box row sums,
// visibility and unit invariance.
#include <hrad/core/builtin_scenes.h>
#include <hrad/core/form_factor.h>
#include <hrad/core/polygon.h>
#include <hrad/core/scene.h>
#include <hrad/core/visibility.h>

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace hrad {
namespace {

using Poly = std::vector<Vec3>;

// --- Closed forms -----------------------------------------------------------

/// Howell C-11: directly opposed parallel rectangles a x b at distance c.
double parallelRectangles(double a, double b, double c) {
    const double X = a / c, Y = b / c;
    const double x1 = std::sqrt(1 + X * X), y1 = std::sqrt(1 + Y * Y);
    return 2.0 / (kPi * X * Y) *
           (std::log(x1 * y1 / std::sqrt(1 + X * X + Y * Y)) + X * y1 * std::atan(X / y1) +
            Y * x1 * std::atan(Y / x1) - X * std::atan(X) - Y * std::atan(Y));
}

/// Howell C-14: perpendicular rectangles sharing an edge of length l, from
/// the one of width w to the one of height h.
double perpendicularRectangles(double l, double w, double h) {
    const double W = w / l, H = h / l, S = W * W + H * H;
    const double a = (1 + W * W) * (1 + H * H) / (1 + S);
    const double b = W * W * (1 + S) / ((1 + W * W) * S);
    const double c = H * H * (1 + S) / ((1 + H * H) * S);
    return 1.0 / (kPi * W) *
           (W * std::atan(1 / W) + H * std::atan(1 / H) -
            std::sqrt(S) * std::atan(1 / std::sqrt(S)) +
            0.25 * (std::log(a) + W * W * std::log(b) + H * H * std::log(c)));
}

/// Howell B-3: differential element below the corner of a parallel a x b
/// rectangle at distance c.
double elementToRectangleCorner(double a, double b, double c) {
    const double A = a / c, B = b / c;
    const double a1 = std::sqrt(1 + A * A), b1 = std::sqrt(1 + B * B);
    return (A / a1 * std::atan(B / a1) + B / b1 * std::atan(A / b1)) / (2 * kPi);
}

/// Howell C-41: coaxial parallel disks, radii r1 (from) and r2, distance h.
double coaxialDisks(double r1, double r2, double h) {
    const double R1 = r1 / h, R2 = r2 / h;
    const double X = 1 + (1 + R2 * R2) / (R1 * R1);
    return 0.5 * (X - std::sqrt(X * X - 4 * (R2 / R1) * (R2 / R1)));
}

// --- Geometry ---------------------------------------------------------------

/// Square [0,s]^2 in the plane z = z0, facing +z (up) or -z (down).
Poly squareXY(double s, double z0, bool up, double x0 = 0, double y0 = 0) {
    if (up) return {{x0, y0, z0}, {x0 + s, y0, z0}, {x0 + s, y0 + s, z0}, {x0, y0 + s, z0}};
    return {{x0, y0, z0}, {x0, y0 + s, z0}, {x0 + s, y0 + s, z0}, {x0 + s, y0, z0}};
}

/// Regular n-gon of circumradius r in the plane z = z0.
Poly disk(double r, int n, double z0, bool up) {
    Poly p;
    for (int i = 0; i < n; ++i) {
        const double t = 2 * kPi * i / n * (up ? 1 : -1);
        p.push_back({r * std::cos(t), r * std::sin(t), z0});
    }
    return p;
}

/// Circumradius of the regular n-gon with the area of the disk of radius r:
/// it removes the first-order polygonisation error of a disk-to-disk
/// factor, leaving O(n^-4) (the boundary perturbation has zero mean).
double equalAreaCircumradius(double r, int n) {
    return r * std::sqrt(2 * kPi / (n * std::sin(2 * kPi / n)));
}

Vec3 normalOf(const Poly& p) {
    return glm::normalize(newellNormal(p));
}

double relErr(double a, double b) {
    return std::abs(a - b) / std::abs(b);
}

Scene sceneOf(const std::vector<Poly>& polys) {
    Scene s;
    s.materials.push_back(Material{"white", Color(0.5), Color(0.0)});
    for (const Poly& p : polys) s.addPatch(p, 0);
    return s;
}

// Parallel squares: receiver on z = 0 facing up, source on z = d facing down.
// Perpendicular: receiver (l x w) on z = 0 facing up, source (l x h) on
// y = 0 facing +y, sharing the edge [0, l] of the x axis.
Poly perpReceiver(double l, double w) {
    return {{0, 0, 0}, {l, 0, 0}, {l, w, 0}, {0, w, 0}};
}
Poly perpSource(double l, double h) {
    return {{0, 0, 0}, {0, 0, h}, {l, 0, h}, {l, 0, 0}};
}

// --- Lambert point-to-polygon -------------------------------------------------

TEST(PointPolygonFormFactor, HowellElementBelowSquareCorner) {
    const Poly src = squareXY(1, 1, false);
    const double f = pointPolygonFormFactor({0, 0, 0}, {0, 0, 1}, src);
    EXPECT_NEAR(f, 0.138532, 5e-7);  // catalogue, 6 digits
    EXPECT_NEAR(f, elementToRectangleCorner(1, 1, 1), 1e-13);
}

TEST(PointPolygonFormFactor, HowellElementBelowSquareCentre) {
    const Poly src = squareXY(1, 1, false);
    const double f = pointPolygonFormFactor({0.5, 0.5, 0}, {0, 0, 1}, src);
    EXPECT_NEAR(f, 0.239456, 5e-7);
    EXPECT_NEAR(f, 4 * elementToRectangleCorner(0.5, 0.5, 1), 1e-13);
}

TEST(PointPolygonFormFactor, OneSidedUnlessTwoSided) {
    const Poly down = squareXY(1, 1, false), up = squareXY(1, 1, true);
    const double f = pointPolygonFormFactor({0.3, 0.2, 0}, {0, 0, 1}, down);
    EXPECT_GT(f, 0.0);
    EXPECT_EQ(pointPolygonFormFactor({0.3, 0.2, 0}, {0, 0, 1}, up), 0.0);
    EXPECT_NEAR(pointPolygonFormFactor({0.3, 0.2, 0}, {0, 0, 1}, up, true), f, 1e-15);
    // A receiver facing away sees nothing.
    EXPECT_EQ(pointPolygonFormFactor({0.3, 0.2, 0}, {0, 0, -1}, down), 0.0);
    // In the source's own plane.
    EXPECT_EQ(pointPolygonFormFactor({2, 2, 1}, {0, 0, 1}, down, true), 0.0);
}

TEST(PointPolygonFormFactor, ClipsSourceToUpperHemisphere) {
    // A wall x = 1 facing -x spanning z in [-1, 1]: only the part above the
    // receiver's horizon (z >= 0) counts.
    const Poly wall = {{1, -1, -1}, {1, -1, 1}, {1, 1, 1}, {1, 1, -1}};
    const Poly upper = {{1, -1, 0}, {1, -1, 1}, {1, 1, 1}, {1, 1, 0}};
    ASSERT_LT(glm::dot(normalOf(wall), Vec3(1, 0, 0)), 0.0);
    const double f = pointPolygonFormFactor({0, 0, 0}, {0, 0, 1}, wall);
    EXPECT_GT(f, 0.0);
    EXPECT_NEAR(f, pointPolygonFormFactor({0, 0, 0}, {0, 0, 1}, upper), 1e-9);
}

TEST(PointPolygonFormFactor, FiniteAndCorrectAtTheSourceEdge) {
    // A point approaching the shared edge of a perpendicular unit square
    // sees it fill half of its projected hemisphere: F -> 1/2.
    const Poly src = perpSource(1, 1);
    for (double y : {1e-3, 1e-6, 1e-9, 1e-12, 1e-15}) {
        const double f = pointPolygonFormFactor({0.5, y, 0}, {0, 0, 1}, src);
        ASSERT_TRUE(std::isfinite(f));
        EXPECT_NEAR(f, 0.5, 2 * y + 1e-9) << "y = " << y;
    }
    // On the edge itself the point lies in the source's plane: a set of
    // measure zero that gets 0, never a NaN.
    EXPECT_EQ(pointPolygonFormFactor({0.5, 0, 0}, {0, 0, 1}, src), 0.0);
}

// --- Quadrature --------------------------------------------------------------

TEST(PolygonQuadrature, WeightsSumToAreaForOrders1To16) {
    const std::vector<Poly> polys = {
        squareXY(2, 0, true),
        {{0, 0, 0}, {3, 0.5, 0.2}, {1, 2, 1}},             // triangle
        {{0, 0, 0}, {4, 0, 0}, {3.5, 2, 0}, {0.5, 3, 0}},  // trapezoid-like quad
        disk(1.5, 6, 0.3, true),                           // hexagon
        disk(1.0, 256, 0.0, false)};
    for (const Poly& p : polys) {
        const double area = polygonArea(p);
        for (int order = 1; order <= 16; ++order) {
            const QuadratureRule r = polygonQuadrature(p, order);
            ASSERT_EQ(r.points.size(), r.weights.size());
            double s = 0.0;
            for (double w : r.weights) s += w;
            EXPECT_NEAR(s, area, 1e-12 * area) << p.size() << " vertices, order " << order;
        }
    }
}

TEST(PolygonQuadrature, IntegratesPolynomialsExactly) {
    // Order n is exact for degree 2n - 1 on parallelograms and 2n - 2 on
    // (Duffy-collapsed) triangles: check x^2 y^2 at order 3.
    auto integrate = [](const Poly& p, int order) {
        const QuadratureRule r = polygonQuadrature(p, order);
        double s = 0.0;
        for (std::size_t i = 0; i < r.points.size(); ++i)
            s += r.weights[i] * r.points[i].x * r.points[i].x * r.points[i].y * r.points[i].y;
        return s;
    };
    EXPECT_NEAR(integrate(squareXY(1, 0, true), 3), 1.0 / 9.0, 1e-15);
    // Over the triangle (0,0),(1,0),(0,1): int x^2 y^2 = 2! 2! / 6! = 1/180.
    EXPECT_NEAR(integrate({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, 3), 1.0 / 180.0, 1e-15);
}

// --- Area to area: Howell's catalogue -----------------------------------------

TEST(PolygonFormFactor, HowellParallelSquaresSideEqualsDistance) {
    const Poly r = squareXY(1, 0, true), s = squareXY(1, 1, false);
    const double f = polygonFormFactor(r, normalOf(r), s);
    EXPECT_LT(relErr(f, 0.199825), 1e-5);
    EXPECT_LT(relErr(f, parallelRectangles(1, 1, 1)), 1e-6);
}

TEST(PolygonFormFactor, HowellParallelSquaresSideTwiceDistance) {
    const Poly r = squareXY(2, 0, true), s = squareXY(2, 1, false);
    const double f = polygonFormFactor(r, normalOf(r), s);
    EXPECT_LT(relErr(f, 0.415253), 1e-5);
    EXPECT_LT(relErr(f, parallelRectangles(2, 2, 1)), 1e-6);
}

TEST(PolygonFormFactor, HowellPerpendicularSquaresSharingAnEdge) {
    const Poly r = perpReceiver(1, 1), s = perpSource(1, 1);
    const double f = polygonFormFactor(r, normalOf(r), s);
    EXPECT_LT(relErr(f, 0.200044), 1e-4);
    EXPECT_LT(relErr(f, perpendicularRectangles(1, 1, 1)), 1e-4);
}

TEST(PolygonFormFactor, HowellPerpendicularRectanglesSharingAnEdge) {
    // Edge l = 1; from the rectangle of width 2l to the square of height l,
    // and back.
    const Poly wide = perpReceiver(1, 2), sq = perpSource(1, 1);
    const double f12 = polygonFormFactor(wide, normalOf(wide), sq);
    EXPECT_LT(relErr(f12, 0.116426), 1e-4);
    EXPECT_LT(relErr(f12, perpendicularRectangles(1, 2, 1)), 1e-4);
    const double f21 = polygonFormFactor(sq, normalOf(sq), wide);
    EXPECT_LT(relErr(f21, 0.232853), 1e-4);
    EXPECT_LT(relErr(f21, perpendicularRectangles(1, 1, 2)), 1e-4);
}

TEST(PolygonFormFactor, HowellCoaxialDisksRadiusEqualsDistance) {
    // Regular 256-gons with the disks' area (see equalAreaCircumradius): the
    // remaining polygonisation error is O(n^-4), about 1e-9.
    const int n = 256;
    const double rc = equalAreaCircumradius(1.0, n);
    const Poly r = disk(rc, n, 0, true), s = disk(rc, n, 1, false);
    ASSERT_NEAR(polygonArea(r), kPi, 1e-12);
    const double f = polygonFormFactor(r, normalOf(r), s);
    EXPECT_LT(relErr(f, 0.381966), 1e-5);
    EXPECT_LT(relErr(f, coaxialDisks(1, 1, 1)), 1e-5);
}

TEST(PolygonFormFactor, ZeroWhenFacingAway) {
    const Poly r = squareXY(1, 0, true);
    EXPECT_EQ(polygonFormFactor(r, normalOf(r), squareXY(1, 1, true)), 0.0);        // back side
    EXPECT_EQ(polygonFormFactor(r, normalOf(r), squareXY(1, -1, false)), 0.0);      // below horizon
    EXPECT_EQ(polygonFormFactor(r, normalOf(r), squareXY(1, 0, true, 2, 0)), 0.0);  // coplanar
}

TEST(PolygonFormFactor, ReciprocityOfNonTrivialPairs) {
    struct Pair {
        Poly a, b;
        double tol;
    };
    const std::vector<Pair> pairs = {
        // Tilted triangle over a trapezoid-like quad.
        {{{0, 0, 0}, {2, 0, 0}, {1.6, 1.5, 0}, {0.2, 1.2, 0}},
         {{0.5, 0.3, 1.2}, {0.4, 1.8, 0.9}, {2.1, 0.8, 1.6}},
         1e-7},
        // Hexagon and a tilted rectangle beside it.
        {disk(0.8, 6, 0, true),
         {{1.5, -1, 0.2}, {1.0, -1, 1.5}, {1.0, 1, 1.5}, {1.5, 1, 0.2}},
         1e-7},
        // Perpendicular rectangles sharing part of an edge (singular kernel).
        {perpReceiver(1, 0.7), {{0.3, 0, 0}, {0.3, 0, 0.8}, {1.6, 0, 0.8}, {1.6, 0, 0}}, 1e-4},
    };
    for (const Pair& p : pairs) {
        const double fab = polygonFormFactor(p.a, normalOf(p.a), p.b);
        const double fba = polygonFormFactor(p.b, normalOf(p.b), p.a);
        ASSERT_GT(fab, 1e-3);
        const double ab = polygonArea(p.a) * fab, ba = polygonArea(p.b) * fba;
        EXPECT_LT(relErr(ab, ba), p.tol) << "A F = " << ab << " vs " << ba;
    }
}

TEST(PolygonFormFactor, ClosedCubeRowsSumToOne) {
    const Scene cube = furnaceScene();
    for (std::size_t i = 0; i < cube.patches.size(); ++i) {
        double sum = 0.0;
        for (std::size_t j = 0; j < cube.patches.size(); ++j) {
            if (i == j) continue;
            sum += polygonFormFactor(cube.patches[i].vertices, cube.patches[i].normal(),
                                     cube.patches[j].vertices);
        }
        // Four shared-edge factors (singular kernel) and one parallel one.
        EXPECT_NEAR(sum, 1.0, 1e-5) << "face " << i;
    }
}

TEST(PolygonFormFactor, UnitInvariance) {
    const Poly r = perpReceiver(1, 2),
               s = {{0.2, 0, 0.1}, {0.2, 0, 1.3}, {1.1, 0, 1.3}, {1.1, 0, 0.1}};
    Poly r2 = r, s2 = s;
    for (Vec3& v : r2) v *= 1000.0;
    for (Vec3& v : s2) v *= 1000.0;
    const double f = polygonFormFactor(r, normalOf(r), s);
    const double f2 = polygonFormFactor(r2, normalOf(r2), s2);
    EXPECT_NEAR(f2, f, 1e-12 * f);
    const double p = pointPolygonFormFactor({0.4, 0.3, 0}, {0, 0, 1}, s);
    EXPECT_NEAR(pointPolygonFormFactor({400, 300, 0}, {0, 0, 1}, s2), p, 1e-12 * p);
}

// --- Visibility ---------------------------------------------------------------

/// Receiver [0,1]^2 at z = 0 (up), source [0,1]^2 at z = 2 (down) and a
/// blocker at z = 1 over x < 0.5. A segment crosses z = 1 at its midpoint,
/// blocked iff x_r + x_s < 1: exactly half of all uniform point pairs, and,
/// by the reflection x -> 1 - x of both squares, exactly half of the
/// kernel-weighted form factor too.
struct HalfBlocked {
    Scene scene;
    HalfBlocked(bool withBlocker = true) {
        std::vector<Poly> polys = {squareXY(1, 0, true), squareXY(1, 2, false)};
        if (withBlocker) polys.push_back({{-1, -1, 1}, {0.5, -1, 1}, {0.5, 2, 1}, {-1, 2, 1}});
        scene = sceneOf(polys);
    }
    const Poly& receiver() const { return scene.patches[0].vertices; }
    const Poly& source() const { return scene.patches[1].vertices; }
};

TEST(VisibleFraction, UnblockedIsOne) {
    const HalfBlocked h(false);
    const Visibility vis(h.scene);
    EXPECT_EQ(visibleFraction(vis, h.receiver(), 0, h.source(), 1, 256, 7), 1.0);
}

TEST(VisibleFraction, HalfBlockedByDesign) {
    const HalfBlocked h;
    const Visibility vis(h.scene);
    const int rays = 4096;
    const double v = visibleFraction(vis, h.receiver(), 0, h.source(), 1, rays, 11);
    // Binomial standard error bounds the stratified one.
    EXPECT_NEAR(v, 0.5, 4 * std::sqrt(0.25 / rays));
    // Deterministic for a seed.
    EXPECT_EQ(visibleFraction(vis, h.receiver(), 0, h.source(), 1, rays, 11), v);
    EXPECT_EQ(vis.raysCast(), std::uint64_t(2 * rays));
}

TEST(VisibleFraction, FullyBlockedIsZero) {
    Scene s = sceneOf({squareXY(1, 0, true), squareXY(1, 2, false), squareXY(3, 1, true, -1, -1)});
    const Visibility vis(s);
    EXPECT_EQ(visibleFraction(vis, s.patches[0].vertices, 0, s.patches[1].vertices, 1, 256, 3),
              0.0);
}

TEST(VisibleFraction, UnitInvariance) {
    HalfBlocked h;
    HalfBlocked big;
    scaleScene(big.scene, 1000.0);
    const Visibility vis(h.scene), visBig(big.scene);
    const int rays = 1024;
    const double a = visibleFraction(vis, h.receiver(), 0, h.source(), 1, rays, 5);
    const double b = visibleFraction(visBig, big.receiver(), 0, big.source(), 1, rays, 5);
    // Same samples up to the scale; single-precision rays may flip one
    // grazing the blocker's edge.
    EXPECT_NEAR(a, b, 2.0 / rays);
}

// --- Monte Carlo ---------------------------------------------------------------

TEST(MonteCarloFormFactor, HowellParallelSquaresWithinFourSigma) {
    const Poly r = squareXY(1, 0, true), s = squareXY(1, 1, false);
    const Estimate e = monteCarloFormFactor(r, normalOf(r), s, normalOf(s), 200000, 42);
    ASSERT_GT(e.standardError, 0.0);
    EXPECT_LT(e.standardError, 0.01 * e.value);
    EXPECT_NEAR(e.value, 0.199825, 4 * e.standardError);
}

TEST(MonteCarloFormFactor, HowellCoaxialDisksWithinFourSigma) {
    const int n = 256;
    const double rc = equalAreaCircumradius(1.0, n);
    const Poly r = disk(rc, n, 0, true), s = disk(rc, n, 1, false);
    const Estimate e = monteCarloFormFactor(r, normalOf(r), s, normalOf(s), 200000, 9);
    EXPECT_NEAR(e.value, coaxialDisks(1, 1, 1), 4 * e.standardError);
}

TEST(MonteCarloFormFactor, HalfBlockedWithVisibility) {
    const HalfBlocked h;
    const Visibility vis(h.scene);
    const double f = polygonFormFactor(h.receiver(), h.scene.patches[0].normal(), h.source());
    EXPECT_LT(relErr(f, parallelRectangles(1, 1, 2)), 1e-6);
    const Estimate e = monteCarloFormFactor(h.receiver(), h.scene.patches[0].normal(), h.source(),
                                            h.scene.patches[1].normal(), 100000, 3, &vis, 0, 1);
    EXPECT_NEAR(e.value, 0.5 * f, 4 * e.standardError);
}

}  // namespace
}  // namespace hrad
