// The patch BVH finds exactly the patches whose boxes pass a test, and the
// regular split tiles its parent.
#include <hrad/core/builtin_scenes.h>
#include <hrad/core/patch_bvh.h>
#include <hrad/core/polygon.h>
#include <hrad/core/sampling.h>
#include <hrad/core/subdivision.h>

#include <gtest/gtest.h>

#include <set>
#include <vector>

namespace hrad {
namespace {

TEST(PatchBvh, QueryVisitsExactlyThePatchesWhoseBoxPasses) {
    const Scene s = builtinScene("cornell");
    const PatchBvh bvh(s);
    Rng rng(7);
    const Bounds3 all = s.bounds();
    for (int trial = 0; trial < 200; ++trial) {
        Bounds3 q;
        for (int k = 0; k < 2; ++k) {
            const Vec3 t(rng.uniform(), rng.uniform(), rng.uniform());
            q.extend(all.lo + t * (all.hi - all.lo));
        }
        std::multiset<int> got;
        const long culled = bvh.query([&](const Bounds3& b) { return b.overlaps(q); },
                                      [&](int p) { got.insert(p); });
        std::multiset<int> want;
        for (int p = 0; p < int(s.patches.size()); ++p)
            if (bvh.patchBounds(p).overlaps(q)) want.insert(p);
        EXPECT_EQ(got, want) << "trial " << trial;
        EXPECT_LE(culled, long(s.patches.size()) - long(want.size()));
    }
}

TEST(PatchBvh, VisitReturningTrueStopsTheQuery) {
    const Scene s = builtinScene("cornell");
    const PatchBvh bvh(s);
    int visits = 0;
    bvh.query([](const Bounds3&) { return true; },
              [&](int) {
                  ++visits;
                  return true;
              });
    EXPECT_EQ(visits, 1);
    visits = 0;
    bvh.query([](const Bounds3&) { return true; }, [&](int) { ++visits; });
    EXPECT_EQ(visits, int(s.patches.size()));
}

TEST(RegularSplit, ChildrenTileTheParent) {
    // A planar quad that is not a parallelogram, in a tilted plane.
    const std::vector<Vec3> quad{{0, 0, 0}, {4, 0, 0}, {3.5, 1.6, 1.2}, {0.5, 2.4, 1.8}};
    const std::vector<Vec3> tri{{0, 0, 2}, {2, 1, 2.5}, {0.5, 2, 3}};
    for (const auto* poly : {&quad, &tri}) {
        const RegularSplit<Vec3> split = regularSplit<Vec3>(*poly);
        ASSERT_EQ(split.corners, int(poly->size()));
        double sum = 0.0;
        for (std::size_t k = 0; k < 4; ++k) {
            const double a = polygonArea(split[k]);
            EXPECT_GT(a, 0.0);
            // Same orientation as the parent.
            EXPECT_GT(glm::dot(newellNormal(split[k]), newellNormal(*poly)), 0.0);
            sum += a;
        }
        EXPECT_NEAR(sum, polygonArea(*poly), 1e-12 * polygonArea(*poly));
    }
    // A triangle's four children are congruent: a quarter of its area each.
    const RegularSplit<Vec3> t = regularSplit<Vec3>(tri);
    for (std::size_t k = 0; k < 4; ++k)
        EXPECT_NEAR(polygonArea(t[k]), 0.25 * polygonArea(tri), 1e-12);
}

}  // namespace
}  // namespace hrad
