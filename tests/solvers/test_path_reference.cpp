#include <hrad/core/builtin_scenes.h>
#include <hrad/core/error.h>
#include <hrad/core/form_factor.h>
#include <hrad/solvers/path_reference.h>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

using namespace hrad;
using namespace hrad::solvers;

TEST(PathReference, FurnaceIsExact) {
    // Closed cube, E = 1 and rho = 0.5 everywhere: B = E / (1 - rho) = 2.
    const Scene s = furnaceScene(1.0, Color(0.5), Color(1.0 / kPi));
    const Visibility vis(s);
    PathReferenceOptions o;
    o.minPaths = 4096;
    const auto pts = samplePatchPoints(s, 2, 7);
    const auto est = pathTraceRadiosity(s, vis, pts, o);
    for (const PointEstimate& e : est) {
        // 5 standard errors, and the error itself must be small.
        EXPECT_NEAR(e.radiosity.x, 2.0, 5 * e.standardError.x + 1e-12);
        EXPECT_LT(e.standardError.x, 0.02);
    }
}

TEST(PathReference, DirectLightMatchesLambert) {
    // A unit square emitter facing down at height 1 over a large dark floor of
    // reflectance 0.5: B at the point below its centre is rho * E * F, with the
    // point-to-square form factor 0.239456 (Howell's catalogue).
    Scene s;
    s.materials.push_back(Material{"floor", Color(0.5), Color(0.0)});
    s.materials.push_back(Material{"light", Color(0.0), Color(1.0)});
    s.addPatch({{-50, -50, 0}, {50, -50, 0}, {50, 50, 0}, {-50, 50, 0}}, 0);
    s.addPatch({{-0.5, -0.5, 1}, {-0.5, 0.5, 1}, {0.5, 0.5, 1}, {0.5, -0.5, 1}}, 1);
    const Visibility vis(s);
    PathReferenceOptions o;
    o.minPaths = 1 << 14;
    const auto est = pathTraceRadiosity(s, vis, {{{0, 0, 0}, {0, 0, 1}}}, o);
    const double exact = 0.5 * kPi * 0.239456;
    EXPECT_NEAR(est[0].radiosity.x, exact, 4 * est[0].standardError.x + 1e-4 * exact);
    EXPECT_LT(est[0].standardError.x, 0.01 * exact);
}

TEST(PathReference, ColouredFurnaceIsExactPerChannel) {
    // Reflectance differs per channel: B_c = E / (1 - rho_c) = 1.25, 2 and 5,
    // so each channel carries its own number of bounces.
    const Color rho(0.2, 0.5, 0.8);
    const Scene s = furnaceScene(1.0, rho, Color(1.0 / kPi));
    const Visibility vis(s);
    PathReferenceOptions o;
    o.minPaths = 4096;
    const auto est = pathTraceRadiosity(s, vis, samplePatchPoints(s, 1, 11), o);
    for (const PointEstimate& e : est)
        for (int c = 0; c < 3; ++c) {
            const double exact = 1.0 / (1.0 - rho[c]);
            EXPECT_NEAR(e.radiosity[c], exact, 5 * e.standardError[c] + 1e-12) << "channel " << c;
            EXPECT_LT(e.standardError[c], 0.02 * exact) << "channel " << c;
        }
}

TEST(PathReference, TiltedEmitterMatchesLambertOffAxis) {
    // A tilted triangular emitter over a floor of reflectance 0.5; nothing
    // else reflects, so B = rho * pi * Le * F at every floor point, with F from
    // Lambert's closed form (clipped to the floor's hemisphere).
    Scene s;
    s.materials.push_back(Material{"floor", Color(0.5), Color(0.0)});
    s.materials.push_back(Material{"light", Color(0.0), Color(2.0)});
    s.addPatch({{-50, -50, 0}, {50, -50, 0}, {50, 50, 0}, {-50, 50, 0}}, 0);
    const std::vector<Vec3> light{{-0.4, -0.3, 0.6}, {0.2, 0.9, 1.4}, {0.8, -0.5, 1.0}};
    const int id = s.addPatch(light, 1);
    ASSERT_LT(s.patches[id].normal().z, 0.0);  // it faces the floor
    const Visibility vis(s);
    PathReferenceOptions o;
    o.minPaths = 1 << 13;
    const std::vector<SurfacePoint> pts{
        {{0, 0, 0}, {0, 0, 1}}, {{1.5, -0.7, 0}, {0, 0, 1}}, {{-2.0, 1.2, 0}, {0, 0, 1}}};
    const auto est = pathTraceRadiosity(s, vis, pts, o);
    for (std::size_t i = 0; i < pts.size(); ++i) {
        const double f = pointPolygonFormFactor(pts[i].position, pts[i].normal, light);
        ASSERT_GT(f, 0.0);
        const double exact = 0.5 * kPi * 2.0 * f;
        EXPECT_NEAR(est[i].radiosity.x, exact, 4 * est[i].standardError.x + 1e-6 * exact)
            << "point " << i;
        EXPECT_LT(est[i].standardError.x, 0.02 * exact) << "point " << i;
    }
}

TEST(PathReference, PointOffTheSceneIsAnError) {
    const Scene s = furnaceScene();
    const Visibility vis(s);
    EXPECT_THROW(pathTraceRadiosity(s, vis, {{{0.5, 0.5, 0.5}, {0, 0, 1}}}, {}), Error);
}

TEST(PathReference, IndependentOfThreadCountAndReproducible) {
    const Scene s = builtinScene("cornell");
    const Visibility vis(s);
    PathReferenceOptions o;
    o.minPaths = 64;
    const auto pts = samplePatchPoints(s, 1, 3);
    const auto a = pathTraceRadiosity(s, vis, pts, o);
    std::vector<PointEstimate> b;
    {
        tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
        b = pathTraceRadiosity(s, vis, pts, o);
    }
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].radiosity, b[i].radiosity);
}
