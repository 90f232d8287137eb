// The kernel-weighted visible fraction: times the unoccluded form factor it
// gives the occluded one, where the plain fraction of rays does not (a low
// wall between two perpendicular squares blocks the far pairs only).
#include <hrad/core/form_factor.h>
#include <hrad/core/sampling.h>
#include <hrad/core/scene.h>
#include <hrad/core/visibility.h>
#include <hrad/core/weighted_visibility.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

namespace hrad {
namespace {

using Poly = std::vector<Vec3>;

/// Floor [0,1]^2 at z = 0 facing up; wall x = 0 facing +x, z in [0, 1];
/// a blocker at x = 0.5, z in [0, 0.25], two-sided, across the floor.
struct FloorWallBlocker {
    const Poly floor = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
    const Poly wall = {{0, 0, 0}, {0, 1, 0}, {0, 1, 1}, {0, 0, 1}};
    const Poly blocker = {{0.5, -1, 0}, {0.5, 2, 0}, {0.5, 2, 0.25}, {0.5, -1, 0.25}};
    const Vec3 nf{0, 0, 1}, nw{1, 0, 0};
    Scene scene = [this] {
        Scene sc;
        sc.materials.push_back(Material{"white", Color(0.5), Color(0.0)});
        sc.addPatch(floor, 0);
        sc.addPatch(wall, 0);
        sc.addPatch(blocker, 0);
        return sc;
    }();
    const Visibility vis{scene};
};

TEST(KernelWeightedVisibleFraction, GivesTheOccludedFormFactor) {
    const FloorWallBlocker g;
    const auto& [floor, wall, blocker, nf, nw, scene, vis] = g;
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

TEST(VisibleFractionByDifference, IsUnbiasedAtSixteenRaysWhereTheRatioIsDark) {
    // The geometry above, estimated as a link does: 16 rays between uniform
    // points, many times over. Area-uniform ends seldom land near the shared
    // edge, where the kernel peaks and nothing is blocked, so the ratio of
    // kernel sums over 16 rays mostly reads the far pairs' visibility and is
    // dark on average (issue 11); the difference estimator subtracts the
    // blocked pairs' kernel alone and is unbiased before its clamp to [0, 1].
    const FloorWallBlocker g;
    const auto& [floor, wall, blocker, nf, nw, scene, vis] = g;
    const Estimate mc = monteCarloFormFactor(floor, nf, wall, nw, 4000000, 9, &vis, 0, 1);
    const double unoccluded = polygonFormFactor(floor, nf, wall);
    Rng rng(5);
    constexpr int kTrials = 4000, kRays = 16;
    double ratio = 0.0, diff = 0.0, diff2 = 0.0;
    std::vector<SegmentQuery> rays(kRays);
    std::vector<std::uint8_t> blocked(kRays);
    for (int t = 0; t < kTrials; ++t) {
        for (SegmentQuery& r : rays)
            r = {Vec3(rng.uniform(), rng.uniform(), 0.0), Vec3(0.0, rng.uniform(), rng.uniform()),
                 0, 1};
        std::fill(blocked.begin(), blocked.end(), 0);
        vis.occluded(rays, blocked);
        ratio += kernelWeightedVisibleFraction(rays, blocked, nf, nw) * unoccluded;
        const double d =
            visibleFractionByDifference(rays, blocked, nf, nw, 1.0, unoccluded) * unoccluded;
        diff += d;
        diff2 += d * d;
    }
    ratio /= kTrials;
    diff /= kTrials;
    const double se = std::sqrt(std::max(diff2 / kTrials - diff * diff, 0.0) / kTrials);
    std::printf("[ 16 rays ] occluded F %.4f +- %.4f: difference %.4f +- %.4f, ratio %.4f\n",
                mc.value, mc.standardError, diff, se, ratio);
    EXPECT_NEAR(diff, mc.value, 4.0 * std::hypot(se, mc.standardError));
    EXPECT_LT(ratio, mc.value - 0.03 * mc.value);
}

TEST(VisibleFractionByDifference, ClampsAndFallsBackToTheRatio) {
    // One ray, blocked, whose kernel alone exceeds the unoccluded factor: 0,
    // not negative. A non-positive factor takes the kernel-weighted ratio.
    const std::vector<SegmentQuery> rays = {{{0, 0, 0}, {0, 0, 0.1}}, {{0, 0, 0}, {0, 0, 1}}};
    const std::vector<std::uint8_t> blocked = {1, 0};
    const Vec3 up(0, 0, 1), down(0, 0, -1);
    EXPECT_EQ(visibleFractionByDifference(rays, blocked, up, down, 1.0, 0.5), 0.0);
    // Only the open ray blocked: 1 - (1 / (pi 2)) / F with F = 1.
    const std::vector<std::uint8_t> far = {0, 1};
    EXPECT_NEAR(visibleFractionByDifference(rays, far, up, down, 1.0, 1.0), 1.0 - 0.5 / kPi, 1e-12);
    EXPECT_EQ(visibleFractionByDifference(rays, far, up, down, 1.0, 0.0),
              kernelWeightedVisibleFraction(rays, far, up, down));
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
