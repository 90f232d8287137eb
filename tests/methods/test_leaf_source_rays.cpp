// The direct rays of the gather at a clustered hierarchy's leaf centroids
// (HierarchicalDMOptions::leafSourceRays). The foot of a box side gathers
// half its hemisphere from the one floor leaf in front of it, so that
// leaf's gathered value, and its shadow-ray noise, reaches the foot nearly
// undamped.
#include <hrad/core/builtin_scenes.h>
#include <hrad/core/solution.h>
#include <hrad/core/visibility.h>
#include <hrad/methods/hierarchical_dm.h>
#include <hrad/solvers/path_reference.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <vector>

using namespace hrad;
using namespace hrad::methods;
using namespace hrad::solvers;

namespace {

/// Points at height d on the sides of the boxes of roomWithBoxGrid(k) whose
/// top lies wholly under the light, at a quarter, a half and three quarters
/// of each face.
std::vector<SurfacePoint> sidePoints(int k, double d) {
    int g = 1;
    while (g * g < k) ++g;
    const double a = 0.4, pitch = 0.9, margin = 0.8;
    const double w = 2.0 * margin + (g - 1) * pitch + a, l0 = 0.25 * w, l1 = 0.75 * w;
    std::vector<SurfacePoint> sides;
    for (int i = 0; i < k; ++i) {
        const double x0 = margin + (i % g) * pitch, z0 = margin + (i / g) * pitch;
        const double x1 = x0 + a, z1 = z0 + a;
        if (x0 < l0 || x1 > l1 || z0 < l0 || z1 > l1) continue;
        for (const double f : {0.25, 0.5, 0.75}) {
            const double x = x0 + f * a, z = z0 + f * a;
            sides.push_back({{x, d, z0}, {0, 0, -1}});
            sides.push_back({{x, d, z1}, {0, 0, 1}});
            sides.push_back({{x0, d, z}, {-1, 0, 0}});
            sides.push_back({{x1, d, z}, {1, 0, 0}});
        }
    }
    return sides;
}

/// Luminance of the display's smooth value at the points, clustered, with
/// the hierarchy's rays seeded by `seed`.
std::vector<double> feet(const Scene& scene, const Visibility& vis, std::uint64_t seed,
                         const std::vector<SurfacePoint>& pts) {
    HierarchicalDMOptions o;
    o.hierarchy.clustering = true;
    o.hierarchy.seed = seed;
    const HierarchicalDMResult r = solveHierarchicalDM(scene, vis, o);
    EXPECT_GT(r.display.stats["clusters"]["count"].get<int>(), 10);
    const SolutionField field(scene, r.display);
    std::vector<double> v;
    for (const SurfacePoint& p : pts)
        v.push_back(
            luminance(field.smooth(findPatch(scene, p.position, p.normal), p.position)));
    return v;
}

}  // namespace

TEST(LeafSourceRays, TheFeetOfTheBoxSidesVaryLittleWithTheSeed) {
    // room-boxes-36 clustered, 192 points 3 mm above the feet of the faces
    // under the light, two seeds: the rms of their relative difference is
    // sqrt(2) times one run's noise. With 64 direct rays at the leaves
    // (the display vertices' budget) it is 1.62%, with 256 0.98%: if the
    // leaves' share of the variance falls as 1/rays, they carried 84% of
    // it at 64 rays. The bound, 1.25%, lies where their share would be
    // halved instead of quartered (0.0162 sqrt(0.16 + 0.84 / 2) = 0.0123).
    constexpr int k = 36;
    const Scene scene = roomWithBoxGrid(k);
    const Visibility vis(scene);
    const std::vector<SurfacePoint> pts = sidePoints(k, 0.003);
    ASSERT_GE(pts.size(), 96u);
    const std::vector<double> a = feet(scene, vis, 1, pts), b = feet(scene, vis, 2, pts);
    double ss = 0.0;
    for (std::size_t i = 0; i < pts.size(); ++i) ss += std::pow(b[i] / a[i] - 1.0, 2);
    const double rms = std::sqrt(ss / double(pts.size()));
    std::printf("[ room-boxes-%d feet, seeds 1 and 2 ] rms relative difference %.4f\n", k, rms);
    EXPECT_LT(rms, 0.0125);
}
