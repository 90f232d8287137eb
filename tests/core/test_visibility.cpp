#include <hrad/core/builtin_scenes.h>
#include <hrad/core/error.h>
#include <hrad/core/visibility.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace hrad;

namespace {

/// Two parallel unit squares facing each other at z = 0 and z = 2, and a
/// blocker square at z = 1 covering x in [0, 0.5].
Scene blockerScene(double scale = 1.0) {
    Scene s;
    s.materials.push_back(Material{"m", Color(0.5), Color(1.0)});
    auto sq = [&](double z, double x0, double x1, bool up) {
        std::vector<Vec3> v{{x0, 0, z}, {x1, 0, z}, {x1, 1, z}, {x0, 1, z}};
        if (!up) std::reverse(v.begin(), v.end());
        for (Vec3& p : v) p *= scale;
        return s.addPatch(v, 0);
    };
    sq(0, 0, 1, true);
    sq(2, 0, 1, false);
    sq(1, 0, 0.5, true);
    return s;
}

}  // namespace

TEST(Visibility, BlockerBlocksOnlyItsSide) {
    const Scene s = blockerScene();
    const Visibility vis(s);
    EXPECT_TRUE(vis.occluded({{0.25, 0.5, 0}, {0.25, 0.5, 2}, 0, 1}));
    EXPECT_FALSE(vis.occluded({{0.75, 0.5, 0}, {0.75, 0.5, 2}, 0, 1}));
    EXPECT_EQ(vis.raysCast(), 2u);
}

TEST(Visibility, EndpointsOnSurfacesDoNotSelfIntersect) {
    // Segments from the floor to the light of the Cornell box through open air:
    // starting and ending exactly on patches must not count as blocked.
    const Scene s = builtinScene("cornell");
    const Visibility vis(s);
    int floor = -1, light = -1;
    for (std::size_t i = 0; i < s.patches.size(); ++i) {
        if (s.groups[s.patches[i].group] == "floor") floor = int(i);
        if (s.groups[s.patches[i].group] == "light") light = int(i);
    }
    ASSERT_GE(floor, 0);
    ASSERT_GE(light, 0);
    // Floor point far from both blocks, under the light's front edge.
    EXPECT_FALSE(vis.occluded({{278, 0, 40}, {278, 548.8, 230}, floor, light}));
    // Floor point under the tall block's top: blocked.
    EXPECT_TRUE(vis.occluded({{400, 0, 350}, {278, 548.8, 280}, floor, light}));
}

TEST(Visibility, BatchedEqualsSingle) {
    const Scene s = blockerScene();
    const Visibility vis(s);
    std::vector<SegmentQuery> q;
    for (int i = 0; i < 1000; ++i) {
        const double x = (i + 0.5) / 1000.0;
        q.push_back({{x, 0.3, 0}, {1 - x, 0.7, 2}, 0, 1});
    }
    std::vector<std::uint8_t> b(q.size());
    vis.occluded(q, b);
    for (std::size_t i = 0; i < q.size(); ++i) EXPECT_EQ(b[i] != 0, vis.occluded(q[i])) << i;
    EXPECT_EQ(vis.raysCast(), 2 * q.size());
}

TEST(Visibility, ScaleInvariant) {
    for (double scale : {1e-3, 1.0, 1e3}) {
        const Scene s = blockerScene(scale);
        const Visibility vis(s);
        EXPECT_NEAR(vis.epsilon(), 1e-6 * s.diameter(), 1e-18 * scale);
        EXPECT_TRUE(vis.occluded({Vec3(0.499, 0.5, 0) * scale, Vec3(0.499, 0.5, 2) * scale, 0, 1}));
        EXPECT_FALSE(
            vis.occluded({Vec3(0.501, 0.5, 0) * scale, Vec3(0.501, 0.5, 2) * scale, 0, 1}));
    }
}

TEST(Visibility, ScaleInvariantAtEveryScaleTheLoaderAccepts) {
    // Float rays overflow near 1e19 and underflow near 1e-19 in scene units;
    // Embree sees the scene in a unit ball instead, so every scale casts the
    // same rays. The pairs below pass 1e-3 from the blocker's edge.
    for (double scale : {1e-40, 1e-19, 1e-6, 1e6, 1e15, 1e19, 1e40}) {
        const Scene s = blockerScene(scale);
        const Visibility vis(s);
        std::vector<SegmentQuery> q;
        std::vector<std::uint8_t> want;
        for (int i = 0; i < 200; ++i) {
            const double x = 0.05 + 0.9 * (i + 0.5) / 200.0;
            if (std::abs(x - 0.5) < 2e-3) continue;
            q.push_back({Vec3(x, 0.3, 0) * scale, Vec3(x, 0.7, 2) * scale, 0, 1});
            want.push_back(x < 0.5);
        }
        std::vector<std::uint8_t> b(q.size());
        vis.occluded(q, b);
        EXPECT_EQ(b, want) << "scale " << scale;
        const RayHit h = vis.intersect(Vec3(0.25, 0.5, 0) * scale, Vec3(0, 0, 3) * scale, 0);
        EXPECT_EQ(h.patch, 2) << "scale " << scale;
        EXPECT_NEAR(h.t, 1.0 / 3.0, 1e-9) << "scale " << scale;
        EXPECT_NEAR(h.point.z / scale, 1.0, 1e-9) << "scale " << scale;
    }
}

TEST(Visibility, DistantOriginsAreMovedToTheSceneOrRefused) {
    const Scene s = blockerScene();
    const Visibility vis(s);
    // 1e7 scene sizes away, looking at the blocker: found, at the right distance.
    const RayHit h = vis.intersect({0.25, 0.5, -1e7}, {0, 0, 1});
    EXPECT_EQ(h.patch, 0);
    EXPECT_NEAR(h.t, 1e7, 1e-3);
    EXPECT_EQ(vis.intersect({0.25, 0.5, -1e7}, {0, 0, -1}).patch, -1);  // looking away
    EXPECT_EQ(vis.intersect({5, 0.5, -1e7}, {0, 0, 1}).patch, -1);      // missing the scene
    // Beyond what double precision can aim, and not finite: an Error, not an abort.
    EXPECT_THROW(vis.intersect({0.25, 1e300, 0.5}, {0, -1, 0}), Error);
    EXPECT_THROW(vis.intersect({0.25, 0.5, kInf}, {0, 0, 1}), Error);
    EXPECT_THROW(vis.intersect({0.25, 0.5, 0}, {0, std::nan(""), 1}), Error);
    EXPECT_THROW(vis.occluded({{0.25, 0.5, 0}, {0.25, std::nan(""), 2}, 0, 1}), Error);
}

TEST(Visibility, IntersectFindsNearestAndIgnoresOwnPatch) {
    const Scene s = blockerScene();
    const Visibility vis(s);
    const RayHit h = vis.intersect({0.25, 0.5, 0}, {0, 0, 1}, 0);
    EXPECT_EQ(h.patch, 2);
    EXPECT_NEAR(h.t, 1.0, 1e-9);
    const RayHit h2 = vis.intersect({0.75, 0.5, 0}, {0, 0, 1}, 0);
    EXPECT_EQ(h2.patch, 1);
    EXPECT_NEAR(h2.point.z, 2.0, 1e-12);
    EXPECT_EQ(vis.intersect({0.75, 0.5, 0}, {0, 0, -1}, 0).patch, -1);
}
