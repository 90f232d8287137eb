// Clustering in hierarchical-dm (Smits, Arvo and Greenberg 1994; Sillion
// 1995): the discontinuity splits on the patch elements under the cluster
// tree, the final gather through cluster links, and the same result for any
// thread count.
#include <hrad/core/builtin_scenes.h>
#include <hrad/core/solution.h>
#include <hrad/core/visibility.h>
#include <hrad/methods/hierarchical_dm.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

using namespace hrad;
using namespace hrad::hierarchy;
using namespace hrad::methods;

namespace {

HierarchicalDMOptions dmOptions(bool clustering, int threads = 0) {
    HierarchicalDMOptions o;
    o.hierarchy.oracle = Oracle::BF;
    o.hierarchy.bfEpsilon = 5e-4;
    o.hierarchy.clustering = clustering;
    o.hierarchy.threads = threads;
    o.displayMesh.refineSize = 0.2;
    o.gatherRays = 16;
    return o;
}

/// Relative L2 difference, weighted by area, of the patches' mean radiosity
/// over their display triangles. The two display meshes differ (each takes
/// the corners of its own hierarchy's leaves as vertices, and D0 lines carry
/// one vertex per side), so values are compared per patch, not per vertex.
double patchMeanDifference(const Scene& scene, const MeshSolution& a, const MeshSolution& b) {
    auto means = [&](const MeshSolution& m) {
        std::vector<Color> sum(scene.patches.size(), Color(0.0));
        std::vector<double> area(scene.patches.size(), 0.0);
        for (std::size_t e = 0; e < m.patch.size(); ++e) {
            sum[m.patch[e]] += m.area[e] * m.radiosity[e];
            area[m.patch[e]] += m.area[e];
        }
        for (std::size_t p = 0; p < sum.size(); ++p)
            if (area[p] > 0.0) sum[p] /= area[p];
        return sum;
    };
    const std::vector<Color> ma = means(a), mb = means(b);
    double num = 0.0, den = 0.0;
    for (std::size_t p = 0; p < ma.size(); ++p)
        for (int c = 0; c < 3; ++c) {
            const double d = ma[p][c] - mb[p][c];
            num += scene.patches[p].area * d * d;
            den += scene.patches[p].area * mb[p][c] * mb[p][c];
        }
    return std::sqrt(num / den);
}

}  // namespace

TEST(HierarchicalDMClustering, AgreesWithTheUnclusteredSolve) {
    // The direct light of the final gather is the same exact computation with
    // or without clusters, and the indirect part differs by what the cluster
    // links' isotropic transfer gets wrong, which the BF threshold bounds.
    const Scene scene = roomWithBoxGrid(6);  // 40 patches
    const Visibility vis(scene);
    const HierarchicalDMResult off = solveHierarchicalDM(scene, vis, dmOptions(false));
    const HierarchicalDMResult on = solveHierarchicalDM(scene, vis, dmOptions(true));
    EXPECT_GT(on.display.stats["clusters"]["count"].get<int>(), 10);
    EXPECT_GT(on.display.stats["discontinuity"]["element_splits"].get<int>(), 50);
    EXPECT_EQ(on.display.stats["discontinuity"]["element_splits"],
              off.display.stats["discontinuity"]["element_splits"]);
    EXPECT_EQ(on.display.stats["links"]["initial_candidates"].get<std::size_t>(), 1u);
    const double diff = patchMeanDifference(scene, on.display, off.display);
    std::printf("[ dm clustering ] patch means, relative L2 against unclustered: %.4f\n", diff);
    EXPECT_LT(diff, 0.02);
}

TEST(HierarchicalDMClustering, BitIdenticalAcrossThreads) {
    const Scene scene = roomWithBoxGrid(6);
    const Visibility vis(scene);
    const HierarchicalDMResult one = solveHierarchicalDM(scene, vis, dmOptions(true, 1));
    const HierarchicalDMResult two = solveHierarchicalDM(scene, vis, dmOptions(true, 2));
    // The wedges are traced in parallel: same segments in the same order.
    EXPECT_EQ(one.discontinuities.points, two.discontinuities.points);
    EXPECT_EQ(one.display.vertices, two.display.vertices);
    ASSERT_EQ(one.display.vertexRadiosity.size(), two.display.vertexRadiosity.size());
    for (std::size_t v = 0; v < one.display.vertexRadiosity.size(); ++v)
        for (int c = 0; c < 3; ++c)
            ASSERT_EQ(one.display.vertexRadiosity[v][c], two.display.vertexRadiosity[v][c]) << v;
    EXPECT_EQ(one.leaves.radiosity, two.leaves.radiosity);
    // The display segments are selected in parallel: the same ones kept,
    // and every segment either kept or dropped.
    const auto& m1 = one.display.stats["display_mesh"];
    const auto& m2 = two.display.stats["display_mesh"];
    EXPECT_EQ(m1["segments_kept"], m2["segments_kept"]);
    const auto& d = one.display.stats["discontinuity"];
    EXPECT_EQ(m1["segments_kept"].get<std::int64_t>() + m1["segments_dropped"].get<std::int64_t>(),
              d["segments_d0"].get<std::int64_t>() + d["segments_d1"].get<std::int64_t>() +
                  d["segments_d2"].get<std::int64_t>());
    EXPECT_GT(m1["segments_dropped"].get<std::int64_t>(), 0);
    EXPECT_EQ(m1["segments_inserted"], m2["segments_inserted"]);
}

TEST(HierarchicalDMClustering, DisplayMeshFollowsTheLeavesNotTheSegments) {
    // A room of boxes casts many more D1/D2 segments than the solution
    // needs: the display mesh keeps those the radiosity jumps across
    // (display_segments.h), so its vertex count stays a small multiple of
    // the hierarchy's leaves (issue 11 asks for a small multiple).
    const Scene scene = roomWithBoxGrid(16);
    const Visibility vis(scene);
    HierarchicalDMOptions o = dmOptions(true);
    o.displayMesh.refineSize = 0.0;  // the leaves' corners and the segments alone
    const HierarchicalDMResult r = solveHierarchicalDM(scene, vis, o);
    const nlohmann::json& dm = r.display.stats["display_mesh"];
    const double leaves = dm["hierarchy_leaves"].get<double>();
    const double vertices = double(r.display.vertices.size());
    const double segments =
        r.display.stats["discontinuity"]["segments_d1"].get<double>() +
        r.display.stats["discontinuity"]["segments_d2"].get<double>();
    std::printf("[ dm size ] %g D1/D2 segments, %g leaves, %g display vertices (%.2f per leaf)\n",
                segments, leaves, vertices, vertices / leaves);
    ASSERT_GT(segments, 200.0);
    EXPECT_GT(dm["segments_dropped"].get<double>(), 0.0);
    EXPECT_LT(vertices, 4.0 * leaves);
}

TEST(HierarchicalDMClustering, VerticesOfLeavesBelowTheMeshFloorTakeTheLeafValue) {
    // Sixteen 6 mm tiles floating over the floor, below the display mesh's
    // floor (1/16 of its size bound: 11.5 mm here): their vertices take
    // the value gathered once at their leaf's centroid. Every other
    // vertex is gathered as without the rule, bit for bit, and a tile's
    // value lies within the scatter of its own vertices' gathers (their
    // shadow and indirect rays' noise) about their mean, plus 0.5% for the
    // light's variation over 6 mm at 2.5 m.
    Scene scene = roomWithBoxGrid(6);
    const int first = int(scene.patches.size());
    for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) {
            const Vec3 o(0.1 + 0.15 * i, 0.5, 0.1 + 0.15 * j), u(0, 0, 0.006), v(0.006, 0, 0);
            scene.addPatch({o, o + u, o + u + v, o + v}, 0);
        }
    const Visibility vis(scene);
    HierarchicalDMOptions o = dmOptions(true);
    o.displayMesh.refineSize = 0.03;
    o.gatherRays = 256;
    const double floor = o.displayMesh.shapeFloor * o.displayMesh.refineSize * scene.diameter();
    ASSERT_GT(floor, 0.006 * std::sqrt(2.0));
    const HierarchicalDMResult on = solveHierarchicalDM(scene, vis, o);
    o.smallLeafVertices = false;
    const HierarchicalDMResult off = solveHierarchicalDM(scene, vis, o);
    const std::int64_t fromLeaves =
        on.display.stats["final_gather"]["vertices_from_small_leaves"].get<std::int64_t>();
    ASSERT_EQ(on.display.vertices, off.display.vertices);
    // Per vertex its tile (-1: none).
    std::vector<int> tileOf(on.display.vertices.size(), -1);
    for (std::size_t e = 0; e < on.display.patch.size(); ++e)
        if (on.display.patch[e] >= first)
            for (std::uint32_t k = on.display.cornerOffset[e]; k < on.display.cornerOffset[e + 1]; ++k)
                tileOf[on.display.corners[k]] = on.display.patch[e] - first;
    std::vector<double> mean(16, 0.0), spread(16, 0.0), count(16, 0.0);
    for (std::size_t i = 0; i < tileOf.size(); ++i)
        if (tileOf[i] >= 0) {
            mean[tileOf[i]] += luminance(off.display.vertexRadiosity[i]);
            count[tileOf[i]] += 1.0;
        }
    for (int k = 0; k < 16; ++k) mean[k] /= count[k];
    for (std::size_t i = 0; i < tileOf.size(); ++i)
        if (tileOf[i] >= 0)
            spread[tileOf[i]] = std::max(spread[tileOf[i]],
                                         std::abs(luminance(off.display.vertexRadiosity[i]) -
                                                  mean[tileOf[i]]));
    std::int64_t tileVertices = 0, same = 0, others = 0;
    double worst = 0.0, widest = 0.0;
    for (std::size_t i = 0; i < tileOf.size(); ++i) {
        const Color a = on.display.vertexRadiosity[i], b = off.display.vertexRadiosity[i];
        if (tileOf[i] >= 0) {
            ++tileVertices;
            const int k = tileOf[i];
            const double change = std::abs(luminance(a) - mean[k]);
            worst = std::max(worst, change / mean[k]);
            widest = std::max(widest, spread[k] / mean[k]);
            EXPECT_LE(change, spread[k] + 0.005 * mean[k]) << "tile " << k;
        } else {
            ++others;
            same += a == b;
        }
    }
    std::printf("[ dm small leaves ] %lld vertices from leaves, %lld on the tiles (largest change "
                "from the tile's mean %.4f, largest scatter of a tile's gathers %.4f), %lld of "
                "%lld others unchanged\n",
                (long long)fromLeaves, (long long)tileVertices, worst, widest, (long long)same,
                (long long)others);
    EXPECT_GE(tileVertices, 64);
    EXPECT_EQ(fromLeaves, tileVertices);
    EXPECT_EQ(same, others);
    EXPECT_EQ(off.display.stats["final_gather"]["vertices_from_small_leaves"].get<std::int64_t>(), 0);
}
