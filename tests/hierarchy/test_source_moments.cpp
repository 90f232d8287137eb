// The final gather with another radiosity than the solve's for its sources
// (HierarchicalSolver::gatherAt's sourceB, the final gather's second pass):
// what a point gathers is linear in the sources' radiosity, and non-negative
// sources give non-negative irradiance, also where a source's first moments
// (source_moments.h) carry a large part of what it sends.
#include <hrad/core/visibility.h>
#include <hrad/hierarchy/hierarchical_solver.h>

#include "room_with_box.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

using namespace hrad;
using namespace hrad::hierarchy;

namespace {

/// Points on a grid over each of the room's patches (inset from the edges
/// by a thousandth), with their patch.
struct Point {
    int patch;
    Vec3 x;
};
std::vector<Point> gridPoints(const Scene& s, int n) {
    std::vector<Point> out;
    for (int p = 0; p < int(s.patches.size()); ++p) {
        const auto& v = s.patches[p].vertices;
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j) {
                const double a = 1e-3 + (1.0 - 2e-3) * i / (n - 1);
                const double b = 1e-3 + (1.0 - 2e-3) * j / (n - 1);
                out.push_back({p, v[0] + a * (v[1] - v[0]) + b * (v[3] - v[0])});
            }
    }
    return out;
}

}  // namespace

TEST(SourceMoments, FinalGatherIsLinearAndNonNegativeInTheSourcesRadiosity) {
    const Scene s = hrad::test::closedRoomWithBox();
    const Visibility vis(s);
    HierarchicalOptions o;  // the linear push keeps the sources' first moments
    o.threads = 1;
    HierarchicalSolver solver(s, vis, o);
    solver.run();
    const ElementTree& t = solver.elements();
    const std::vector<int> leaves = t.leaves();
    const std::span<const Color> B = solver.radiosity();

    // Every source at a fifth of the solve's radiosity: a fifth of the
    // irradiance, moments and all.
    const double k = 0.2;
    std::vector<Color> leafB(leaves.size());
    for (std::size_t i = 0; i < leaves.size(); ++i) leafB[i] = k * B[leaves[i]];
    const std::vector<Color> scaled = pulledUp(t, leaves, leafB);
    // Each patch at its own random fraction of the solve's radiosity,
    // between a thousandth and one (the first gather pass found a source
    // five times darker than the solve in a stress scene).
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    std::vector<double> f(s.patches.size());
    for (double& x : f) x = std::pow(10.0, -3.0 * u(rng));
    for (std::size_t i = 0; i < leaves.size(); ++i)
        leafB[i] = f[std::size_t(t.patch(leaves[i]))] * B[leaves[i]];
    const std::vector<Color> mixed = pulledUp(t, leaves, leafB);

    double worstLinear = 0.0, lowest = kInf;
    int lit = 0;
    const std::vector<Point> pts = gridPoints(s, 9);
    for (const Point& p : pts) {
        std::uint64_t rays = 0;
        const Color a = solver.gatherAt(p.patch, p.x, false, 4, 3, rays);
        const Color same = solver.gatherAt(p.patch, p.x, false, 4, 3, rays, 0.02, B);
        const Color b = solver.gatherAt(p.patch, p.x, false, 4, 3, rays, 0.02, scaled);
        const Color m = solver.gatherAt(p.patch, p.x, false, 4, 3, rays, 0.02, mixed);
        if (a.x > 0.0) ++lit;
        for (int c = 0; c < 3; ++c) {
            // The solve's own radiosity given as sourceB is the default.
            EXPECT_NEAR(same[c], a[c], 1e-12 * std::abs(a[c]));
            worstLinear =
                std::max(worstLinear, std::abs(b[c] - k * a[c]) / std::max(k * a[c], 1e-300));
            lowest = std::min(lowest, m[c]);
        }
    }
    std::printf("[ moments ] %zu points: worst relative departure from linearity %.3g, lowest "
                "irradiance from darkened sources %.3g\n",
                pts.size(), worstLinear, lowest);
    ASSERT_GT(lit, int(pts.size()) / 2);
    EXPECT_LT(worstLinear, 1e-12);
    EXPECT_GE(lowest, 0.0);
}
