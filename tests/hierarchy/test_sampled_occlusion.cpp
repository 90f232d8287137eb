// Light through a small hole: a link whose shadow rays are all blocked is not
// thereby invisible. A floor lit by a far light through a 0.1 x 0.1 hole in an
// opaque plate between them (1% of the floor's area) gets, at the level of
// most of its links, 16 rays that all miss the hole and a peak ray that hits
// the plate. Read as "no part visible", such a link bounded the kernel by
// [0, 0] and was dropped, and most of the light through the hole was lost
// (the bookcase of the furnished room lost its back wall that way: 40% too
// dark).
#include "room_with_box.h"

#include <hrad/core/form_factor.h>
#include <hrad/core/visibility.h>
#include <hrad/hierarchy/hierarchical_method.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace hrad::hierarchy {
namespace {

// Unit floor (y = 0, patch 0) under a far light [-0.5, 1.5]^2 at y = 10,
// facing down, with a black one-sided plate at y = 0.5 between them, cut
// around the hole [0.7, 0.8]^2. The light is far, so that the kernel barely
// varies over the floor and the oracle takes coarse links to the visibility
// test.
constexpr double kH0 = 0.7, kH1 = 0.8, kPlate = 0.5, kLight = 10.0, kL0 = -0.5, kL1 = 1.5;

Scene floorUnderHole() {
    using test::addQuad;
    Scene s;
    s.materials.push_back(Material{"floor", Color(0.5), Color(0.0)});
    s.materials.push_back(Material{"light", Color(0.0), Color(5.0)});
    s.materials.push_back(Material{"black", Color(0.0), Color(0.0)});
    addQuad(s, {0, 0, 0}, {0, 0, 1}, {1, 0, 0}, 0);  // floor, +y
    addQuad(s, {kL0, kLight, kL0}, {kL1 - kL0, 0, 0}, {0, 0, kL1 - kL0}, 1);  // light, -y
    // The plate [-0.5, 1.5]^2 (every ray from the floor to the light crosses
    // it) around the hole.
    const double y = kPlate, a = -0.5, b = 1.5;
    addQuad(s, {a, y, a}, {0, 0, kH0 - a}, {b - a, 0, 0}, 2);  // plate, +y
    addQuad(s, {a, y, kH1}, {0, 0, b - kH1}, {b - a, 0, 0}, 2);
    addQuad(s, {a, y, kH0}, {0, 0, kH1 - kH0}, {kH0 - a, 0, 0}, 2);
    addQuad(s, {kH1, y, kH0}, {0, 0, kH1 - kH0}, {b - kH1, 0, 0}, 2);
    return s;
}

/// Exact radiosity of the floor at p: the light seen through the hole is the
/// hole projected from p onto the light's plane, clipped to the light.
double exactFloor(Vec3 p) {
    const double k = kLight / kPlate;
    auto on = [&](double h, double q) { return std::clamp(q + k * (h - q), kL0, kL1); };
    const double x0 = on(kH0, p.x), x1 = on(kH1, p.x), z0 = on(kH0, p.z), z1 = on(kH1, p.z);
    if (x1 <= x0 || z1 <= z0) return 0.0;
    const std::vector<Vec3> seen{{x0, kLight, z0}, {x1, kLight, z0}, {x1, kLight, z1}, {x0, kLight, z1}};
    return 0.5 * kPi * 5.0 * pointPolygonFormFactor(p, Vec3(0, 1, 0), seen, true);
}

TEST(SampledOcclusion, LightThroughASmallHoleReachesTheFloor) {
    const Scene scene = floorUnderHole();
    const Visibility vis(scene);
    HierarchicalOptions o;
    o.finalGather = false;  // the solve's own leaf values: each the mean over its leaf
    // A tolerance below the power through the hole (1.7e-5 of the light's),
    // so that the oracle must resolve it.
    o.boundsEpsilon = 2e-6;
    const MeshSolution m = solveHierarchical(scene, vis, o);
    double got = 0.0;
    for (std::size_t e = 0; e < m.size(); ++e)
        if (m.patch[e] == 0) got += luminance(m.radiosity[e]) * m.area[e];
    // The exact power leaving the floor: the midpoint rule on a 400 x 400 grid.
    const int n = 400;
    double want = 0.0;
    for (int i = 0; i < n; ++i)
        for (int k = 0; k < n; ++k)
            want += exactFloor(Vec3((i + 0.5) / n, 0.0, (k + 0.5) / n)) / (double(n) * n);
    std::printf("[ hole ] floor power %.5g, exact %.5g (ratio %.3f)\n", got, want, got / want);
    ASSERT_GT(want, 0.0);
    // Measured 0.996; with an upper bound of 0 for links whose rays are all
    // blocked, 0.365 (and 0.608 at a tolerance of 2e-7).
    EXPECT_NEAR(got / want, 1.0, 0.05);
}

}  // namespace
}  // namespace hrad::hierarchy
