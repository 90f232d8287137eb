// The final gather of hierarchical-dm: direct light exact where the links
// say fully visible, converging to the occluded factor where partly
// visible, rays shared among many lights by contribution; the display mesh
// sized by the solution; results independent of the thread count.
#include <hrad/core/error.h>
#include <hrad/core/form_factor.h>
#include <hrad/core/polygon.h>
#include <hrad/core/sampling.h>
#include <hrad/core/visibility.h>
#include <hrad/hierarchy/hierarchical_solver.h>
#include <hrad/methods/direct_gather.h>
#include <hrad/methods/hierarchical_dm.h>

#include "visible_factor.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

using namespace hrad;
using namespace hrad::hierarchy;
using namespace hrad::dm;
using namespace hrad::methods;
using hrad::testing::visibleFactor;

namespace {

void addQuad(Scene& s, Vec3 o, Vec3 u, Vec3 v, int material) {
    s.addPatch({o, o + u, o + u + v, o + v}, material);
}

/// A floor (side 4, facing up) under square lights of side `side` at height
/// 2 facing down, k x k of them on a grid over the floor, each of exitance
/// 1 / k^2 (the same total power for any k), and, when `occluder`, a black
/// square (side 0.8) at height 1 over the floor's centre.
Scene lightsOverFloor(int k, double side, bool occluder) {
    Scene s;
    s.materials.push_back(Material{"floor", Color(0.5), Color(0.0)});
    s.materials.push_back(Material{"light", Color(0.0), Color(1.0 / (kPi * k * k))});
    s.materials.push_back(Material{"black", Color(0.0), Color(0.0)});
    addQuad(s, {-2, 0, -2}, {0, 0, 4}, {4, 0, 0}, 0);
    for (int i = 0; i < k; ++i)
        for (int j = 0; j < k; ++j) {
            const double cx = -1.5 + 3.0 * (i + 0.5) / k, cz = -1.5 + 3.0 * (j + 0.5) / k;
            addQuad(s, {cx - side / 2, 2, cz - side / 2}, {side, 0, 0}, {0, 0, side}, 1);
        }
    if (occluder) addQuad(s, {-0.4, 1, -0.4}, {0, 0, 0.8}, {0.8, 0, 0}, 2);
    return s;
}

/// Exact direct irradiance at floor point x from every light of s.
double exactDirect(const Scene& s, bool occluder, Vec3 x) {
    double h = 0.0;
    const int occ = occluder ? int(s.patches.size()) - 1 : -1;
    for (std::size_t p = 0; p < s.patches.size(); ++p) {
        const Material& m = s.material(s.patches[p]);
        if (!m.isEmitter()) continue;
        const double F = occ >= 0 ? visibleFactor(s, occ, s.patches[p].vertices, x)
                                  : pointPolygonFormFactor(x, {0, 1, 0}, s.patches[p].vertices);
        h += m.exitance().x * F;
    }
    return h;
}

struct Solved {
    Scene scene;
    Visibility vis;
    HierarchicalSolver solver;
    explicit Solved(Scene s) : scene(std::move(s)), vis(scene), solver(scene, vis, {}) {
        solver.run();
    }
};

/// Stratified points on the floor, away from its rim.
std::vector<Vec3> floorPoints(int n) {
    std::vector<Vec3> out;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
            out.push_back({-1.9 + 3.8 * (i + 0.5) / n, 0.0, -1.9 + 3.8 * (j + 0.5) / n});
    return out;
}

}  // namespace

TEST(DirectGather, FullyVisiblePointsTakeTheExactUnoccludedFactor) {
    const Solved s(lightsOverFloor(2, 0.5, false));
    const DirectGather g(s.scene, s.vis, s.solver.elements(), s.solver.links(), 64);
    DirectGatherCounts c;
    for (const Vec3& x : floorPoints(9)) {
        const double got = g.at(0, x, 7, c).x;
        const double exact = exactDirect(s.scene, false, x);
        EXPECT_NEAR(got, exact, 1e-12 * exact) << x.x << " " << x.z;
    }
    // Nothing hides a light: every emitter link is fully visible, no ray.
    EXPECT_EQ(c.rays, 0u);
    EXPECT_EQ(c.sampledLinks, 0u);
    EXPECT_GT(c.fullLinks, 0u);
}

TEST(DirectGather, PartlyVisiblePointsConvergeToTheOccludedFactor) {
    const Solved s(lightsOverFloor(1, 1.0, true));
    std::vector<Vec3> penumbra;
    for (const Vec3& x : floorPoints(40)) {
        const double open = pointPolygonFormFactor(x, {0, 1, 0}, s.scene.patches[1].vertices);
        const double vis = visibleFactor(s.scene, 2, s.scene.patches[1].vertices, x);
        if (vis > 1e-3 * open && vis < (1 - 1e-3) * open) penumbra.push_back(x);
    }
    ASSERT_GT(penumbra.size(), 50u);
    double last = 1.0;
    for (const int rays : {4, 16, 64, 256, 1024}) {
        const DirectGather g(s.scene, s.vis, s.solver.elements(), s.solver.links(), rays);
        double se = 0.0, ref = 0.0;
        DirectGatherCounts c;
        for (std::size_t i = 0; i < penumbra.size(); ++i) {
            const double exact = exactDirect(s.scene, true, penumbra[i]);
            const double got = g.at(0, penumbra[i], hashSeed(i), c).x;
            se += (got - exact) * (got - exact);
            ref += exact * exact;
        }
        const double rms = std::sqrt(se / ref);
        std::printf("[ gather ] %3d rays: penumbra rms rel %.4f, %.1f rays per point\n", rays, rms,
                    double(c.rays) / penumbra.size());
        EXPECT_GT(c.rays, 0u);
        // Stratified rays: the error falls about as rays^(-3/4); each
        // quadrupling must at least take off a quarter of it.
        EXPECT_LT(rms, 0.75 * last + 1e-4) << rays;
        last = rms;
    }
    EXPECT_LT(last, 0.01);
}

TEST(DirectGather, ManyLightsDoNotMultiplyTheRays) {
    // 4 and 36 lights of the same total power over a partly shadowed floor:
    // at the same error, the rays per point must grow far less than the
    // emitter count (nine times).
    double rays[2], err[2];
    const int ks[2] = {2, 6};
    for (int t = 0; t < 2; ++t) {
        const Solved s(lightsOverFloor(ks[t], 0.9 / ks[t], true));
        const DirectGather g(s.scene, s.vis, s.solver.elements(), s.solver.links(), 64);
        DirectGatherCounts c;
        double se = 0.0, ref = 0.0;
        const std::vector<Vec3> pts = floorPoints(24);
        for (std::size_t i = 0; i < pts.size(); ++i) {
            const double exact = exactDirect(s.scene, true, pts[i]);
            const double got = g.at(0, pts[i], hashSeed(i), c).x;
            se += (got - exact) * (got - exact);
            ref += exact * exact;
        }
        rays[t] = double(c.rays) / pts.size();
        err[t] = std::sqrt(se / ref);
        std::printf("[ gather ] %2d lights: %.1f rays per point, rms rel %.4f, %llu exact links\n",
                    ks[t] * ks[t], rays[t], err[t], (unsigned long long)c.fullLinks);
    }
    EXPECT_LT(err[0], 0.02);
    EXPECT_LT(err[1], 0.02);
    // Below 2 x 64 rays per point by construction; nine times the lights
    // must cost less than three times the rays.
    EXPECT_LT(rays[1], 128.0);
    EXPECT_LT(rays[1], 3.0 * rays[0]);
}

TEST(DirectGather, ManyLightsDrawnByEstimatedSharesGatherAsLambertsShares) {
    // 36 small lights (more than kExactShareEmitters), far from the floor:
    // their shares are centroid estimates and Lambert's factor is evaluated
    // only for the lights drawn. With 8 rays a point draws few of them; the
    // mean over seeds is that of the gather whose shares are Lambert's
    // factors (the estimate moves rays among the lights, not the mean).
    const int k = 6;
    ASSERT_GT(k * k, DirectGather::kExactShareEmitters);
    const Solved s(lightsOverFloor(k, 0.15, true));
    const DirectGather estimated(s.scene, s.vis, s.solver.elements(), s.solver.links(), 8);
    const DirectGather exact(s.scene, s.vis, s.solver.elements(), s.solver.links(), 8, k * k);
    const std::vector<Vec3> pts = {{0.3, 0.0, 0.1}, {-0.2, 0.0, 0.45}, {0.55, 0.0, -0.5},
                                   {0.0, 0.0, 0.0}, {-0.7, 0.0, -0.1}};
    DirectGatherCounts ce, cx;
    const int n = 400;
    for (std::size_t i = 0; i < pts.size(); ++i) {
        double sum[2] = {0, 0}, sum2[2] = {0, 0};
        for (int seed = 0; seed < n; ++seed) {
            const std::uint64_t key = hashSeed(i, std::uint64_t(seed));
            const double h[2] = {estimated.at(0, pts[i], key, ce).x, exact.at(0, pts[i], key, cx).x};
            for (int m = 0; m < 2; ++m) sum[m] += h[m], sum2[m] += h[m] * h[m];
        }
        double mean[2], var[2];
        for (int m = 0; m < 2; ++m) {
            mean[m] = sum[m] / n;
            var[m] = std::max(sum2[m] / n - mean[m] * mean[m], 0.0) / n;
        }
        const double se = std::sqrt(var[0] + var[1]);
        std::printf("[ gather ] (%.2f, %.2f): estimated shares %.6f, Lambert's %.6f, se %.6f\n",
                    pts[i].x, pts[i].z, mean[0], mean[1], se);
        EXPECT_GT(mean[1], 0.0) << i;
        EXPECT_NEAR(mean[0], mean[1], 4.0 * se) << i;
    }
    // Every light is far: Lambert's factor only for the lights drawn, where
    // the other gather evaluates it for every light met whole.
    std::printf("[ gather ] %llu lights met whole, %llu drawn, %llu factors (Lambert's shares: %llu)\n",
                (unsigned long long)(ce.sampledLinks + ce.skippedLinks),
                (unsigned long long)ce.sampledLinks, (unsigned long long)ce.factors,
                (unsigned long long)cx.factors);
    EXPECT_EQ(ce.factors, ce.sampledLinks);
    EXPECT_EQ(cx.factors, cx.sampledLinks + cx.skippedLinks);
    EXPECT_LT(double(ce.sampledLinks), 0.75 * double(ce.sampledLinks + ce.skippedLinks));
}

TEST(DirectGather, AWallUnderAWideLightIsNotDarkenedByTheVisibleFraction) {
    // The side of a box amid boxes (issue 11): a wall (x = 0, facing +x,
    // 0.4 high) under a wide light (20 x 20 at height 3, facing down) with a
    // long plate of the same height 0.5 in front of it. From a point low on
    // the wall the plate hides the light beyond a line, the far part, where
    // the kernel is small; the near part above the plate, where it peaks,
    // is open. Uniform rays seldom land at the peak, so the ratio of kernel
    // sums reads the far part's visibility and is dark on average (-0.9% at
    // 64 rays here); the unoccluded factor less the blocked rays' kernel is
    // unbiased before its clamp (-0.03%).
    Scene s;
    s.materials.push_back(Material{"wall", Color(0.5), Color(0.0)});
    s.materials.push_back(Material{"light", Color(0.0), Color(1.0 / kPi)});
    s.materials.push_back(Material{"black", Color(0.0), Color(0.0)});
    addQuad(s, {0, 0, -1}, {0, 0.4, 0}, {0, 0, 2}, 0);        // wall, +x
    addQuad(s, {0, 3, -10}, {20, 0, 0}, {0, 0, 20}, 1);       // light, -y
    addQuad(s, {0.5, 0, -100}, {0, 0, 200}, {0, 0.4, 0}, 2);  // plate, -x
    ASSERT_GT(s.patches[0].normal().x, 0.99);
    ASSERT_LT(s.patches[1].normal().y, -0.99);
    ASSERT_LT(s.patches[2].normal().x, -0.99);
    const Solved solved(std::move(s));
    const Scene& sc = solved.scene;
    const DirectGather g(sc, solved.vis, solved.solver.elements(), solved.solver.links(), 64);
    const Vec3 n(1, 0, 0);
    double got = 0.0, exact = 0.0;
    DirectGatherCounts c;
    int k = 0;
    for (const double y : {0.05, 0.1, 0.15, 0.2})
        for (const double z : {-0.5, 0.0, 0.5}) {
            const Vec3 x(0, y, z);
            // The plate's top edge seen from x meets the light's plane at
            // X = 0.5 (3 - y) / (0.4 - y): the light beyond it is hidden.
            const double cut = 0.5 * (3.0 - y) / (0.4 - y);
            const std::vector<Vec3> open =
                clipToHalfSpace(sc.patches[1].vertices, Vec3(cut, 3, 0), Vec3(-1, 0, 0));
            const double F = pointPolygonFormFactor(x, n, open);
            ASSERT_GT(F, 0.0);
            ASSERT_LT(F, 0.95 * pointPolygonFormFactor(x, n, sc.patches[1].vertices));
            constexpr int kSeeds = 2000;
            for (int i = 0; i < kSeeds; ++i) got += g.at(0, x, hashSeed(k, i), c).x / kSeeds;
            exact += F;
            ++k;
        }
    const double bias = got / exact - 1.0;
    std::printf("[ gather ] wall under a wide light: mean signed error %+.4f\n", bias);
    EXPECT_GT(c.sampledLinks, 0u);
    // 24,000 gathers of 64 rays: the mean's own spread is about 0.1%.
    EXPECT_NEAR(bias, 0.0, 0.004);
}

TEST(DirectGather, BadRayCountIsRefused) {
    const Solved s(lightsOverFloor(1, 1.0, false));
    EXPECT_THROW((DirectGather{s.scene, s.vis, s.solver.elements(), s.solver.links(), 0}), Error);
}

namespace {

HierarchicalDMResult solveDM(const Scene& s, int threads, double jump, double refine = 0.03) {
    const Visibility vis(s);
    HierarchicalDMOptions o;
    o.displayMesh.refineSize = refine;
    o.hierarchy.threads = threads;
    o.segmentJump = jump;
    return solveHierarchicalDM(s, vis, o);
}

}  // namespace

TEST(DisplayMesh, VertexCountFollowsTheLeavesNotTheSegments) {
    // Four lights over a floor with an occluder: hundreds of D1/D2 segments,
    // most of them inside the penumbrae, where the light varies smoothly.
    const Scene s = lightsOverFloor(2, 0.5, true);
    // Without Delaunay refinement (--dm-mesh-size 0) the mesh is the
    // segments' and the leaves' corners alone.
    const HierarchicalDMResult kept = solveDM(s, 0, 0.0, 0.0), sized = solveDM(s, 0, 0.1, 0.0);
    const auto& dk = kept.display.stats["display_mesh"];
    const auto& ds = sized.display.stats["display_mesh"];
    const double leaves = ds["hierarchy_leaves"].get<double>();
    std::printf(
        "[ dm ] leaves %.0f; all segments: %lld kept, %zu vertices; sized: %lld kept, "
        "%lld dropped, %zu vertices\n",
        leaves, (long long)dk["segments_kept"].get<std::int64_t>(), kept.display.vertices.size(),
        (long long)ds["segments_kept"].get<std::int64_t>(),
        (long long)ds["segments_dropped"].get<std::int64_t>(), sized.display.vertices.size());
    EXPECT_GT(ds["segments_dropped"].get<std::int64_t>(), 0);
    EXPECT_LT(sized.display.vertices.size(), kept.display.vertices.size());
    EXPECT_LE(double(sized.display.vertices.size()), 3.0 * leaves);
}

TEST(DisplayMesh, GatherIsBitIdenticalAcrossThreadCountsAndReruns) {
    const Scene s = lightsOverFloor(2, 0.5, true);
    const HierarchicalDMResult a = solveDM(s, 1, 0.1);
    for (const int threads : {2, 1, 2}) {
        const HierarchicalDMResult b = solveDM(s, threads, 0.1);
        ASSERT_EQ(a.display.vertices.size(), b.display.vertices.size()) << threads;
        ASSERT_EQ(a.display.size(), b.display.size()) << threads;
        EXPECT_EQ(a.display.corners, b.display.corners) << threads;
        for (std::size_t v = 0; v < a.display.vertices.size(); ++v) {
            ASSERT_EQ(a.display.vertices[v], b.display.vertices[v]) << threads;
            ASSERT_EQ(a.display.vertexRadiosity[v], b.display.vertexRadiosity[v]) << threads;
        }
        for (std::size_t e = 0; e < a.display.size(); ++e)
            ASSERT_EQ(a.display.radiosity[e], b.display.radiosity[e]) << threads;
        EXPECT_EQ(a.display.stats["final_gather"]["rays"], b.display.stats["final_gather"]["rays"]);
    }
}

TEST(DisplayMesh, RefinementByGatheredValuesKeepsTheLeafBudgetAndThreadCounts) {
    // Without Delaunay refinement, the refinement by gathered values adds
    // vertices where the light's interpolation needs them, within
    // --dm-vertices-per-leaf (a round's closure may overshoot a little), and
    // gives the same mesh and values at 1 and 2 threads.
    const Scene s = lightsOverFloor(2, 0.5, true);
    auto solve = [&](int threads, double tolerance) {
        const Visibility vis(s);
        HierarchicalDMOptions o;
        o.displayMesh.refineSize = 0.0;
        o.refineTolerance = tolerance;
        o.verticesPerLeaf = 3.0;
        o.hierarchy.threads = threads;
        return solveHierarchicalDM(s, vis, o);
    };
    const HierarchicalDMResult plain = solve(1, 0.0), a = solve(1, 0.02);
    const auto& r = a.display.stats["display_mesh"]["refinement"];
    const double leaves = a.display.stats["display_mesh"]["hierarchy_leaves"].get<double>();
    std::printf("[ dm ] leaves %.0f; vertices %zu unrefined, %zu refined (%lld edges split)\n",
                leaves, plain.display.vertices.size(), a.display.vertices.size(),
                (long long)r["edges_split"].get<std::int64_t>());
    EXPECT_GT(r["edges_split"].get<std::int64_t>(), 0);
    EXPECT_GT(a.display.vertices.size(), plain.display.vertices.size());
    EXPECT_LE(double(a.display.vertices.size()), 1.25 * 3.0 * leaves);
    const HierarchicalDMResult b = solve(2, 0.02);
    ASSERT_EQ(a.display.vertices.size(), b.display.vertices.size());
    EXPECT_EQ(a.display.corners, b.display.corners);
    for (std::size_t v = 0; v < a.display.vertices.size(); ++v) {
        ASSERT_EQ(a.display.vertices[v], b.display.vertices[v]);
        ASSERT_EQ(a.display.vertexRadiosity[v], b.display.vertexRadiosity[v]);
    }
    for (std::size_t e = 0; e < a.display.size(); ++e)
        ASSERT_EQ(a.display.radiosity[e], b.display.radiosity[e]);
    EXPECT_EQ(a.display.stats["final_gather"]["rays"], b.display.stats["final_gather"]["rays"]);
}
