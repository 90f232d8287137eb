// What the final gather visits (HierarchicalSolver::gatherAt's
// GatherCounts): the links of the point's leaf and ancestors, and its
// sources by class, which is how stats.json's final_gather.indirect_visits
// says where a display gather's work goes.
#include <hrad/core/builtin_scenes.h>
#include <hrad/core/visibility.h>
#include <hrad/hierarchy/element_tree.h>
#include <hrad/hierarchy/hierarchical_solver.h>
#include <hrad/hierarchy/links.h>

#include "visible_factor.h"

#include <gtest/gtest.h>

using namespace hrad;
using namespace hrad::hierarchy;

TEST(GatherCounts, CountTheLinksReadAndTheSourcesByHowTheyAreSeen) {
    // A light over a floor with an occluder between: points in the
    // penumbra see the light partly, the others fully or not at all.
    const Scene s = hrad::testing::shadowScene();
    const Visibility vis(s);
    HierarchicalSolver solver(s, vis, HierarchicalOptions{});
    solver.run();
    const ElementTree& t = solver.elements();
    const LinkSet& L = solver.links();
    constexpr int kRays = 4;
    int penumbra = 0;
    for (int i = 0; i < 24; ++i)
        for (int j = 0; j < 24; ++j) {
            const Vec3 x(-1.95 + 3.9 * (i + 0.5) / 24, 0.0, -1.95 + 3.9 * (j + 0.5) / 24);
            GatherCounts c, f;
            std::uint64_t rays = 0, r0 = 0, rf = 0;
            const Color h = solver.gatherAt(0, x, false, kRays, 7, rays, 0.02, {}, 1.0, 0, {}, {},
                                            0, &c);
            // Counting changes nothing.
            const Color h0 = solver.gatherAt(0, x, false, kRays, 7, r0);
            EXPECT_EQ(h.x, h0.x);
            EXPECT_EQ(rays, r0);
            // The links read are those of the leaf and of its ancestors.
            const int leaf = t.locate(0, x);
            std::uint64_t atLeaf = L.offset[leaf + 1] - L.offset[leaf], above = 0;
            for (int e = t.parent(leaf); e >= 0; e = t.parent(e))
                above += L.offset[e + 1] - L.offset[e];
            EXPECT_EQ(c.points, 1u);
            EXPECT_EQ(c.linksAtLeaf, atLeaf);
            EXPECT_EQ(c.linksAtAncestors, above);
            EXPECT_EQ(c.linksAtClustersAbove, 0u);
            // Without clusters every partly visible source casts kRays rays.
            EXPECT_EQ(rays, kRays * c.sourcesRays);
            EXPECT_EQ(c.sourcesFraction, 0u);
            EXPECT_EQ(c.clustersFull + c.clustersRays + c.clustersFraction, 0u);
            // The point sees the light, which emits: at least one emitting source.
            const double exact = hrad::testing::visibleFactor(s, 2, s.patches[1].vertices, x);
            if (exact > 1e-9) EXPECT_GE(c.emitterSources, 1u) << x.x << " " << x.z;
            // With share 0 the partly visible sources take their link's
            // fraction instead: the same sources, none with rays.
            solver.gatherAt(0, x, false, kRays, 7, rf, 0.02, {}, 0.0, 0, {}, {}, 0, &f);
            EXPECT_EQ(rf, 0u);
            EXPECT_EQ(f.sourcesRays, 0u);
            EXPECT_EQ(f.sourcesFraction, c.sourcesRays);
            EXPECT_EQ(f.sourcesFull, c.sourcesFull);
            if (c.sourcesRays > 0) ++penumbra;
        }
    // The shadow has a penumbra, and it is not the whole floor.
    EXPECT_GT(penumbra, 0);
    EXPECT_LT(penumbra, 24 * 24);
}
