// The sources' radiosity of a clustered hierarchy's display gather
// (HierarchicalDMOptions::leafSourceGather): the gather at the leaves'
// centroids, not the solve's pushed values, which bring a floor strip's
// mean visibility of the light to the foot of a box standing on it.
#include <hrad/core/builtin_scenes.h>
#include <hrad/core/solution.h>
#include <hrad/core/visibility.h>
#include <hrad/methods/hierarchical_dm.h>
#include <hrad/solvers/path_reference.h>

#include <gtest/gtest.h>

#include <cstdio>
#include <vector>

using namespace hrad;
using namespace hrad::methods;
using namespace hrad::solvers;

namespace {

/// Points a distance d from the foot of every face of the boxes whose
/// top lies wholly under the light of roomWithBoxGrid(k): on each side at
/// height d (`sides`), and on the floor d in front of it (`floor`), at the
/// middle of the face and a quarter of the way along it.
void footPoints(int k, double d, std::vector<SurfacePoint>& sides,
                std::vector<SurfacePoint>& floor) {
    int g = 1;
    while (g * g < k) ++g;
    const double a = 0.4, pitch = 0.9, margin = 0.8;
    const double w = 2.0 * margin + (g - 1) * pitch + a, l0 = 0.25 * w, l1 = 0.75 * w;
    for (int i = 0; i < k; ++i) {
        const double x0 = margin + (i % g) * pitch, z0 = margin + (i / g) * pitch;
        const double x1 = x0 + a, z1 = z0 + a;
        if (x0 < l0 || x1 > l1 || z0 < l0 || z1 > l1) continue;
        for (const double f : {0.5, 0.25}) {
            const double x = x0 + f * a, z = z0 + f * a;
            sides.push_back({{x, d, z0}, {0, 0, -1}});
            sides.push_back({{x, d, z1}, {0, 0, 1}});
            sides.push_back({{x0, d, z}, {-1, 0, 0}});
            sides.push_back({{x1, d, z}, {1, 0, 0}});
            floor.push_back({{x, 0, z0 - d}, {0, 1, 0}});
            floor.push_back({{x, 0, z1 + d}, {0, 1, 0}});
            floor.push_back({{x0 - d, 0, z}, {0, 1, 0}});
            floor.push_back({{x1 + d, 0, z}, {0, 1, 0}});
        }
    }
}

struct FootErrors {
    double sides = 0.0, floor = 0.0;  ///< mean signed relative error (luminance), vertex values
};

FootErrors footErrors(const Scene& scene, const Visibility& vis, int k, bool leafSourceGather,
                      const std::vector<PointEstimate>& rs, const std::vector<PointEstimate>& rf) {
    std::vector<SurfacePoint> sides, floor;
    footPoints(k, 0.003, sides, floor);
    HierarchicalDMOptions o;
    o.hierarchy.clustering = true;
    o.leafSourceGather = leafSourceGather;
    const HierarchicalDMResult r = solveHierarchicalDM(scene, vis, o);
    EXPECT_GT(r.display.stats["clusters"]["count"].get<int>(), 10);
    const SolutionField field(scene, r.display);
    auto mean = [&](const std::vector<SurfacePoint>& pts, const std::vector<PointEstimate>& ref) {
        double sum = 0.0;
        for (std::size_t i = 0; i < pts.size(); ++i) {
            const int patch = findPatch(scene, pts[i].position, pts[i].normal);
            sum += luminance(field.smooth(patch, pts[i].position)) / luminance(ref[i].radiosity) -
                   1.0;
        }
        return sum / double(pts.size());
    };
    return {mean(sides, rs), mean(floor, rf)};
}

}  // namespace

TEST(LeafSourceGather, TheFootOfABoxUnderTheLightIsNotTooBright) {
    // room-boxes-36 clustered: the floor strips between the boxes link to
    // the light's elements at a level where each link is partly visible and
    // within the oracle's tolerance; the solve pushes the strip's mean
    // visibility to the leaf at a box's foot, which sees none of the light
    // beyond the box. The box side's foot gathers mostly from that leaf
    // (half its hemisphere is floor within a few millimetres of the foot).
    // Against path tracing (8,192 paths a point, standard error about 0.5%
    // a point, 0.1% of the mean), 3 mm from the feet of the faces under the
    // light: from the solve's sources the sides read +24.3% and the floor
    // +13.4%; from the leaves' gathers +11.2% and +10.9%. What is left is
    // the sources' flat value over a leaf, whose centroid lies a few
    // centimetres from the foot, where the floor and the side are brighter.
    constexpr int k = 36;
    const Scene scene = roomWithBoxGrid(k);
    const Visibility vis(scene);
    std::vector<SurfacePoint> sides, floor;
    footPoints(k, 0.003, sides, floor);
    ASSERT_GE(sides.size(), 16u);
    PathReferenceOptions po;
    po.minPaths = 8192;
    const std::vector<PointEstimate> rs = pathTraceRadiosity(scene, vis, sides, po);
    const std::vector<PointEstimate> rf = pathTraceRadiosity(scene, vis, floor, po);
    const FootErrors e = footErrors(scene, vis, k, true, rs, rf);
    std::printf("[ room-boxes-%d feet ] mean signed error: sides %+.4f, floor %+.4f\n", k,
                e.sides, e.floor);
    EXPECT_LT(std::abs(e.sides), 0.16);
    EXPECT_LT(std::abs(e.floor), 0.125);
}
