// The kernel-weighted visible fraction: times the unoccluded form factor it
// gives the occluded one, where the plain fraction of rays does not (a low
// wall between two perpendicular squares blocks the far pairs only).
#include <hrad/core/form_factor.h>
#include <hrad/core/sampling.h>
#include <hrad/core/scene.h>
#include <hrad/core/visibility.h>
#include <hrad/core/weighted_visibility.h>

#include <gtest/gtest.h>

#include <vector>

namespace hrad {
namespace {

using Poly = std::vector<Vec3>;

TEST(KernelWeightedVisibleFraction, GivesTheOccludedFormFactor) {
    // Floor [0,1]^2 at z = 0 facing up; wall x = 0 facing +x, z in [0, 1];
    // a blocker at x = 0.5, z in [0, 0.25], two-sided, across the floor.
    const Poly floor = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    const Poly wall = {{0, 0, 0}, {0, 1, 0}, {0, 1, 1}, {0, 0, 1}};
    const Poly blocker = {{0.5, -1, 0}, {0.5, 2, 0}, {0.5, 2, 0.25}, {0.5, -1, 0.25}};
    Scene scene;
    scene.materials.push_back(Material{"white", Color(0.5), Color(0.0)});
    scene.addPatch(floor, 0);
    scene.addPatch(wall, 0);
    scene.addPatch(blocker, 0);
    const Visibility vis(scene);
    const Vec3 nf(0, 0, 1), nw(1, 0, 0);
    // The occluded factor floor -> wall, by Monte Carlo over point pairs.
    const Estimate mc = monteCarloFormFactor(floor, nf, wall, nw, 400000, 9, &vis, 0, 1);
    const double unoccluded = polygonFormFactor(floor, nf, wall);
    // Shadow rays between uniform points, as a link casts them.
    Rng rng(4);
    std::vector<SegmentQuery> rays;
    for (int i = 0; i < 20000; ++i) {
        const Vec3 x(rng.uniform(), rng.uniform(), 0.0), y(0.0, rng.uniform(), rng.uniform());
        rays.push_back({x, y, 0, 1});
    }
    std::vector<std::uint8_t> blocked(rays.size(), 0);
    vis.occluded(rays, blocked);
    std::size_t open = 0;
    for (std::uint8_t b : blocked) open += b == 0;
    const double plain = double(open) / double(rays.size());
    const double weighted = kernelWeightedVisibleFraction(rays, blocked, nf, nw);
    // The ratio estimator's own spread at 20000 rays is about 1% of F here;
    // the plain fraction is off by far more (the near pairs are never blocked).
    EXPECT_NEAR(weighted * unoccluded, mc.value, 4 * mc.standardError + 0.02 * mc.value);
    EXPECT_GT(std::abs(plain * unoccluded - mc.value), 0.1 * mc.value);
    std::printf("[ weighted visibility ] occluded F %.4f +- %.4f, weighted %.4f, plain %.4f\n",
                mc.value, mc.standardError, weighted * unoccluded, plain * unoccluded);
}

TEST(KernelWeightedVisibleFraction, PlainFractionWhereNoRayCarriesWeight) {
    // Rays along the receiver's plane carry no kernel: the count decides.
    const std::vector<SegmentQuery> rays = {{{0, 0, 0}, {1, 0, 0}}, {{0, 0, 0}, {2, 0, 0}}};
    const std::vector<std::uint8_t> blocked = {1, 0};
    EXPECT_EQ(kernelWeightedVisibleFraction(rays, blocked, Vec3(0, 0, 1), Vec3(-1, 0, 0)), 0.5);
    EXPECT_EQ(kernelWeightedVisibleFraction({}, {}, Vec3(0, 0, 1), Vec3(-1, 0, 0)), 0.0);
}

}  // namespace
}  // namespace hrad
