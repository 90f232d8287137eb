// The final gather's partly visible sources without rays
// (HierarchicalSolver::gatherAt with a sampled share below 1): they take
// their link's visible fraction, which the oracle accepted over the link's
// receiver, instead of rays from the point.
#include <hrad/core/builtin_scenes.h>
#include <hrad/core/form_factor.h>
#include <hrad/core/visibility.h>
#include <hrad/hierarchy/element_tree.h>
#include <hrad/hierarchy/hierarchical_solver.h>
#include <hrad/hierarchy/links.h>

#include "visible_factor.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

using namespace hrad;
using namespace hrad::hierarchy;

namespace {

using hrad::testing::shadowScene;

struct Errors {
    double rmsPenumbra = 0.0;  ///< relative to the unoccluded factor
    double worstLit = 0.0;
    std::uint64_t rays = 0;
    int penumbra = 0;
};

Errors gatherErrors(const Scene& s, const HierarchicalSolver& solver, double share,
                    int maxSampled = 0) {
    Errors out;
    double sum = 0.0, ref = 0.0;
    for (int i = 0; i < 40; ++i)
        for (int j = 0; j < 40; ++j) {
            const Vec3 x(-1.95 + 3.9 * (i + 0.5) / 40, 0.0, -1.95 + 3.9 * (j + 0.5) / 40);
            const double exact = hrad::testing::visibleFactor(s, 2, s.patches[1].vertices, x);
            const double open = pointPolygonFormFactor(x, {0, 1, 0}, s.patches[1].vertices);
            const double got =
                solver.gatherAt(0, x, false, 4, 7, out.rays, 0.02, {}, share, maxSampled).x;
            if (exact >= open * (1 - 1e-12)) {
                out.worstLit = std::max(out.worstLit, std::abs(got - exact) / exact);
            } else if (exact > 1e-12) {
                ++out.penumbra;
                sum += (got - exact) * (got - exact);
                ref += open * open;
            }
        }
    out.rmsPenumbra = std::sqrt(sum / ref);
    return out;
}

}  // namespace

TEST(IndirectShare, LinkFractionsReplaceRaysWithinTheOraclesAccuracy) {
    const Scene s = shadowScene();
    const Visibility vis(s);
    HierarchicalSolver solver(s, vis, HierarchicalOptions{});
    solver.run();
    const Errors rays = gatherErrors(s, solver, 1.0);
    const Errors none = gatherErrors(s, solver, 0.0);
    const Errors most = gatherErrors(s, solver, 0.9);
    const Errors two = gatherErrors(s, solver, 1.0, 2);
    std::printf(
        "[ share ] penumbra points %d: rms rel %.4f (rays, %llu), %.4f (share 0.9, %llu), "
        "%.4f (link fractions, %llu)\n",
        rays.penumbra, rays.rmsPenumbra, (unsigned long long)rays.rays, most.rmsPenumbra,
        (unsigned long long)most.rays, none.rmsPenumbra, (unsigned long long)none.rays);
    ASSERT_GT(rays.penumbra, 100);
    // A point that sees the whole light through fully visible links takes
    // Lambert's exact factor (or its far field, within its tolerance); one
    // whose leaf's link is partly visible, from rays that all arrive, too,
    // or from the link's fraction below 1.
    const double exactness = 1e-9 + HierarchicalOptions{}.farFieldTolerance;
    EXPECT_LT(rays.worstLit, exactness);
    EXPECT_LT(most.worstLit, exactness);
    EXPECT_LT(none.worstLit, 0.02);
    // No element source casts a ray at share 0; at 0.9 fewer than at 1.
    EXPECT_EQ(none.rays, 0u);
    EXPECT_GT(rays.rays, 0u);
    EXPECT_LT(most.rays, rays.rays);
    EXPECT_GT(most.rays, 0u);
    // At most 2 sources of 4 rays per point, and the points that see 2 or
    // fewer sources partly keep all their rays.
    EXPECT_LE(two.rays, 40u * 40u * 2u * 4u);
    EXPECT_LT(two.rays, rays.rays);
    EXPECT_LT(two.rmsPenumbra, 0.05);
    // The link's fraction is the visible part averaged over its receiver,
    // a leaf the oracle made small where the visibility varies: in the
    // penumbra it errs by the visibility's variation over one leaf.
    EXPECT_LT(none.rmsPenumbra, 0.05);
    // At 0.9 only the dimmest tenth of the partly visible light goes
    // without rays: within a tenth of the link fractions' error of the rays'.
    EXPECT_LT(most.rmsPenumbra, rays.rmsPenumbra + 0.1 * none.rmsPenumbra);
}

TEST(IndirectShare, ElementsReachedThroughClusterLinksShareTheCap) {
    // With clustering, a floor point's sources include the members of
    // cluster sources (light and occluder), which have no link of their own:
    // they take their cluster link's visible fraction unless they are among
    // the brightest that cast rays.
    const Scene s = shadowScene();
    const Visibility vis(s);
    HierarchicalOptions o;
    o.clustering = true;
    HierarchicalSolver solver(s, vis, o);
    solver.run();
    const Errors capped = gatherErrors(s, solver, 1.0, 1);
    const Errors rays = gatherErrors(s, solver, 1.0);
    EXPECT_LE(capped.rays, 40u * 40u * 1u * 4u);
    EXPECT_LE(capped.rays, rays.rays);
    EXPECT_LT(capped.rmsPenumbra, 0.05);
}

TEST(IndirectShare, EveryRayCastSourceOfAClusteredRoomIsUnderTheCap) {
    // In a room of boxes, a large receiver's centroid often sees a box side
    // from behind, and sources reached through cluster links have no polygon
    // of their own link: neither may cast rays beyond the cap. At most
    // `cap` sources of 4 rays per point, clusters included, while without
    // the cap many points cast more.
    const Scene s = builtinScene("room-boxes-16");
    const Visibility vis(s);
    HierarchicalOptions o;
    o.clustering = true;
    HierarchicalSolver solver(s, vis, o);
    solver.run();
    const ElementTree& t = solver.elements();
    ASSERT_GT(t.clusterCount(), 0);
    const std::vector<double> fractions = solver.linkVisibleFractions();
    int points = 0, bound = 0;
    double all = 0.0, some = 0.0;
    for (int p = 0; p < int(s.patches.size()); ++p) {
        const std::vector<int> leaves = t.patchLeaves(p);
        for (std::size_t k = 0; k < leaves.size() && k < 8; ++k) {
            const Vec3 x = t.centroid(leaves[k]);
            for (const int cap : {1, 4}) {
                std::uint64_t r0 = 0, r1 = 0;
                const Color a = solver.gatherAt(p, x, true, 4, 11 + k, r0, 0.02, {}, 1.0, 0);
                const Color b =
                    solver.gatherAt(p, x, true, 4, 11 + k, r1, 0.02, {}, 1.0, cap, fractions);
                ASSERT_LE(r1, std::uint64_t(4 * cap)) << p << " " << k << " cap " << cap;
                bound += r0 > std::uint64_t(4 * cap) ? 1 : 0;
                if (cap == 4) {
                    all += luminance(a);
                    some += luminance(b);
                }
            }
            ++points;
        }
    }
    std::printf("[ room-boxes-16, clustered ] %d points, cap binding %d times, reflected light "
                "capped / all rays %.4f\n",
                points, bound, some / all);
    EXPECT_GT(points, 300);
    EXPECT_GT(bound, points / 4);
    // The sources without rays take the visible fraction of their link over
    // its receiver: the total light the points gather stays close to the
    // rays' (both estimate the same visible parts).
    EXPECT_NEAR(some / all, 1.0, 0.05);
}

TEST(IndirectShare, PrecomputedLinkFractionsGiveTheSameGather) {
    // The fractions evaluated once per link (linkVisibleFractions) are the
    // ones each gather would evaluate itself; and the cap alone (share 1)
    // picks by the k-th largest contribution the same sources as a share a
    // hair below 1, which sorts them all.
    const Scene s = shadowScene();
    const Visibility vis(s);
    HierarchicalOptions o;
    o.clustering = true;
    HierarchicalSolver solver(s, vis, o);
    solver.run();
    const std::vector<double> fractions = solver.linkVisibleFractions();
    const LinkSet& L = solver.links();
    const ElementTree& t = solver.elements();
    ASSERT_EQ(fractions.size(), L.size());
    int elementLinks = 0;
    for (std::size_t l = 0; l < L.size(); ++l) {
        // A cluster receiver's links are gathered by their F: no fraction.
        if (t.kind(L.receiver[l]) == ElementTree::Kind::Cluster) {
            EXPECT_EQ(fractions[l], -1.0) << l;
            continue;
        }
        if (t.kind(L.source[l]) != ElementTree::Kind::Cluster) ++elementLinks;
        EXPECT_TRUE(fractions[l] == -1.0 || (fractions[l] >= 0.0 && fractions[l] <= 1.0)) << l;
    }
    EXPECT_GT(elementLinks, 10);
    int compared = 0;
    for (int i = 0; i < 20; ++i)
        for (int j = 0; j < 20; ++j) {
            const Vec3 x(-1.9 + 3.8 * (i + 0.5) / 20, 0.0, -1.9 + 3.8 * (j + 0.5) / 20);
            for (const int cap : {1, 2}) {
                std::uint64_t r0 = 0, r1 = 0, r2 = 0;
                const Color a = solver.gatherAt(0, x, false, 4, 7, r0, 0.02, {}, 1.0, cap);
                const Color b =
                    solver.gatherAt(0, x, false, 4, 7, r1, 0.02, {}, 1.0, cap, fractions);
                const Color c = solver.gatherAt(0, x, false, 4, 7, r2, 0.02, {}, 1.0 - 1e-12, cap);
                ASSERT_EQ(a, b) << i << " " << j;
                ASSERT_EQ(r0, r1);
                ASSERT_EQ(a, c) << i << " " << j;
                ASSERT_EQ(r0, r2);
                ++compared;
            }
        }
    EXPECT_EQ(compared, 800);
}

TEST(IndirectShare, GroupedLinkFactorsGiveTheSameGather) {
    // gatherFactors evaluates each link's source at all the points below its
    // receiver at once; a gather from those rows is the gather at one point
    // alone, bit for bit, with and without clusters.
    const Scene s = shadowScene();
    const Visibility vis(s);
    for (const bool clustering : {false, true}) {
        HierarchicalOptions o;
        o.clustering = clustering;
        HierarchicalSolver solver(s, vis, o);
        solver.run();
        std::vector<Vec3> xs;
        for (int i = 0; i < 24; ++i)
            for (int j = 0; j < 24; ++j)
                xs.push_back({-1.9 + 3.8 * (i + 0.5) / 24, 0.0, -1.9 + 3.8 * (j + 0.5) / 24});
        std::vector<std::size_t> row;
        const std::vector<double> F = solver.gatherFactors(0, xs, row);
        ASSERT_EQ(row.size(), xs.size() + 1);
        EXPECT_GT(row.back(), xs.size());
        for (std::size_t i = 0; i < xs.size(); ++i) {
            std::uint64_t r0 = 0, r1 = 0;
            const Color a = solver.gatherAt(0, xs[i], false, 4, 7 + i, r0, 0.02, {}, 1.0, 2);
            const Color b = solver.gatherAt(
                0, xs[i], false, 4, 7 + i, r1, 0.02, {}, 1.0, 2, {},
                std::span<const double>(F).subspan(row[i], row[i + 1] - row[i]));
            ASSERT_EQ(a, b) << clustering << " " << i;
            ASSERT_EQ(r0, r1);
        }
    }
}
