// The hemicube (Cohen and Greenberg 1985) against Lambert's exact
// point-to-polygon factor, which is what a hemicube at a point estimates.
#include <hrad/core/builtin_scenes.h>
#include <hrad/core/form_factor.h>
#include <hrad/core/scene.h>
#include <hrad/core/visibility.h>

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace hrad {
namespace {

using Poly = std::vector<Vec3>;

Scene sceneOf(const std::vector<Poly>& polys) {
    Scene s;
    s.materials.push_back(Material{"white", Color(0.5), Color(0.0)});
    for (const Poly& p : polys) s.addPatch(p, 0);
    return s;
}

Poly squareXY(double s, double z0, bool up, double x0 = 0, double y0 = 0) {
    if (up) return {{x0, y0, z0}, {x0 + s, y0, z0}, {x0 + s, y0 + s, z0}, {x0, y0 + s, z0}};
    return {{x0, y0, z0}, {x0, y0 + s, z0}, {x0 + s, y0 + s, z0}, {x0 + s, y0, z0}};
}

/// Hemicube factor from `p` on patch 0 to patch `target`.
double hemicubeFactor(const Hemicube& hc, const Scene& s, Vec3 p, int target) {
    const Visibility vis(s);
    std::vector<double> f(s.patches.size(), 0.0);
    hemicubePatchFormFactors(hc, vis, p, s.patches[0].normal(), 0, f);
    return f[target];
}

TEST(Hemicube, PixelLayoutAndTotal) {
    for (int res : {2, 8, 32, 128, 512}) {
        const Hemicube hc(res);
        EXPECT_EQ(hc.pixels().size(), std::size_t(3 * res * res));  // res^2 + 4 res^2/2
        for (const Hemicube::Pixel& px : hc.pixels()) {
            ASSERT_GT(px.dff, 0.0);
            ASSERT_GE(px.dir.z, 0.0);
            ASSERT_NEAR(glm::length(px.dir), 1.0, 1e-14);
        }
    }
    // Delta form factors at pixel centres are a midpoint rule for the
    // hemisphere's integral of cos / pi = 1: second order, so the error
    // drops by 16 when the resolution grows by 4.
    double prevErr = 0.0;
    for (int res : {8, 32, 128, 512}) {
        const double err = std::abs(Hemicube(res).totalDeltaFormFactor() - 1.0);
        EXPECT_LT(err, 1.0 / (res * res)) << "res " << res;
        if (prevErr > 0.0) {
            EXPECT_GT(prevErr / err, 14.0) << "res " << res;
            EXPECT_LT(prevErr / err, 18.0) << "res " << res;
        }
        prevErr = err;
    }
}

TEST(Hemicube, ClosedCubeSeesSomethingInEveryPixel) {
    const Scene cube = furnaceScene();
    const Visibility vis(cube);
    const Hemicube hc(64);
    std::vector<double> f(cube.patches.size(), 0.0);
    const Vec3 p = cube.patches[0].centroid + Vec3(0.13, -0.07, 0.0);
    hemicubePatchFormFactors(hc, vis, p, cube.patches[0].normal(), 0, f);
    double sum = 0.0;
    for (double x : f) sum += x;
    EXPECT_NEAR(sum, hc.totalDeltaFormFactor(), 1e-12);
    EXPECT_EQ(f[0], 0.0);  // a patch never sees itself
    for (std::size_t j = 1; j < f.size(); ++j) {
        const double exact =
            pointPolygonFormFactor(p, cube.patches[0].normal(), cube.patches[j].vertices);
        EXPECT_NEAR(f[j], exact, 0.02 * exact) << "face " << j;
    }
}

/// Relative hemicube error for a few configurations; the hemicube estimates
/// the point-to-polygon factor at its centre, which Lambert gives exactly.
struct Config {
    const char* name;
    Scene scene;
    Vec3 p;
};

std::vector<Config> configs() {
    std::vector<Config> c;
    // Parallel coaxial squares, side = distance, from the receiver's centre.
    c.push_back(
        {"parallel", sceneOf({squareXY(1, 0, true), squareXY(1, 1, false)}), {0.5, 0.5, 0}});
    // Perpendicular squares sharing an edge, from the receiver's centre.
    c.push_back({"perpendicular",
                 sceneOf({{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}},
                          {{0, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 0, 0}}}),
                 {0.5, 0.5, 0}});
    // An off-axis, rotated source.
    c.push_back({"skew",
                 sceneOf({squareXY(1, 0, true),
                          {{0.9, 0.1, 0.8}, {0.3, 0.6, 1.1}, {0.8, 1.4, 1.5}, {1.5, 0.8, 1.1}}}),
                 {0.37, 0.61, 0}});
    return c;
}

TEST(Hemicube, ErrorFallsWithResolutionAndIsBelowOnePercentAt256) {
    for (const Config& c : configs()) {
        const double exact =
            pointPolygonFormFactor(c.p, c.scene.patches[0].normal(), c.scene.patches[1].vertices);
        ASSERT_GT(exact, 0.01);
        std::vector<double> err;
        for (int res : {32, 64, 128, 256}) {
            const double f = hemicubeFactor(Hemicube(res), c.scene, c.p, 1);
            err.push_back(std::abs(f - exact) / exact);
            RecordProperty(std::string(c.name) + "_err_" + std::to_string(res),
                           std::to_string(err.back()));
        }
        EXPECT_LT(err[3], 0.01) << c.name;
        // Aliasing at the source's edges makes the error O(1/res) but not
        // monotone; a factor 8 in resolution must still show.
        EXPECT_LT(err[3], 0.5 * err[0] + 1e-4) << c.name;
    }
}

TEST(Hemicube, HalfBlockedSource) {
    // From the centre of [0,1]^2 at z = 0, a blocker at z = 1 over x < 0.5
    // hides exactly the half x < 0.5 of the source at z = 2.
    const Scene s = sceneOf({squareXY(1, 0, true),
                             squareXY(1, 2, false),
                             {{-1, -1, 1}, {0.5, -1, 1}, {0.5, 2, 1}, {-1, 2, 1}}});
    const Vec3 p(0.5, 0.5, 0);
    const double exact = 0.5 * pointPolygonFormFactor(p, {0, 0, 1}, s.patches[1].vertices);
    const double f = hemicubeFactor(Hemicube(256), s, p, 1);
    EXPECT_NEAR(f, exact, 0.01 * exact);
}

TEST(Hemicube, UnitInvariance) {
    Scene s = sceneOf({squareXY(1, 0, true), squareXY(1, 1, false)});
    const Hemicube hc(64);
    const double f = hemicubeFactor(hc, s, {0.4, 0.45, 0}, 1);
    scaleScene(s, 1000.0);
    const double g = hemicubeFactor(hc, s, {400, 450, 0}, 1);
    // A pixel ray grazing an edge may flip in single precision.
    EXPECT_NEAR(f, g, 4 * hc.pixels().front().dff);
}

}  // namespace
}  // namespace hrad
