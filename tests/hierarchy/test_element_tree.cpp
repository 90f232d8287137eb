// Element trees: subdivision rules, tiling, keys and point location.
#include <hrad/core/polygon.h>
#include <hrad/core/scene.h>
#include <hrad/hierarchy/element_tree.h>

#include <gtest/gtest.h>

#include <cmath>
#include <set>

using namespace hrad;
using namespace hrad::hierarchy;

namespace {

Scene shapesScene() {
    Scene s;
    s.materials.push_back(Material{"white", Color(0.5), Color(0.0)});
    s.addPatch({{0, 0, 0}, {2, 0, 0}, {2.5, 1, 0}, {0, 1.5, 0}}, 0);  // convex quad
    s.addPatch({{0, 0, 1}, {1, 0, 1}, {0, 1, 1}}, 0);                 // triangle
    std::vector<Vec3> penta;
    for (int i = 0; i < 5; ++i)
        penta.push_back({3 + std::cos(2 * kPi * i / 5), std::sin(2 * kPi * i / 5), 0.5});
    s.addPatch(penta, 0);
    return s;
}

}  // namespace

TEST(ElementTree, RootsArePatches) {
    const Scene s = shapesScene();
    const ElementTree t(s);
    ASSERT_EQ(t.size(), 3);
    for (int p = 0; p < 3; ++p) {
        EXPECT_EQ(t.root(p), p);
        EXPECT_EQ(t.patch(p), p);
        EXPECT_TRUE(t.isLeaf(p));
        EXPECT_NEAR(t.area(p), s.patches[p].area, 1e-12);
        EXPECT_NEAR(glm::length(t.centroid(p) - s.patches[p].centroid), 0.0, 1e-12);
    }
}

TEST(ElementTree, SplitRulesTileTheParent) {
    const Scene s = shapesScene();
    ElementTree t(s);
    EXPECT_EQ(t.subdivide(0), 4);  // quad: quadtree
    EXPECT_EQ(t.subdivide(1), 4);  // triangle: 4-way
    EXPECT_EQ(t.subdivide(2), 2);  // pentagon: 2-way
    EXPECT_EQ(t.subdivide(0), 4);  // idempotent
    EXPECT_EQ(t.size(), 3 + 4 + 4 + 2);
    for (int e = 0; e < 3; ++e) {
        double sum = 0.0;
        for (int c = t.firstChild(e); c < t.firstChild(e) + t.childCount(e); ++c) {
            EXPECT_EQ(t.parent(c), e);
            EXPECT_EQ(t.level(c), 1);
            EXPECT_EQ(t.patch(c), e);
            EXPECT_TRUE(isConvex2d(t.polygon2d(c)));
            EXPECT_GT(signedArea2d(t.polygon2d(c)), 0.0);  // counter-clockwise
            sum += t.area(c);
            // World corners lie in the patch plane.
            for (const Vec3& v : t.polygon(c))
                EXPECT_NEAR(s.patches[e].frame.height(v), 0.0, 1e-12);
        }
        EXPECT_NEAR(sum, t.area(e), 1e-12 * t.area(e));
    }
    // Quad children are quads, triangle children triangles.
    EXPECT_EQ(t.polygon2d(t.firstChild(0)).size(), 4u);
    EXPECT_EQ(t.polygon2d(t.firstChild(1)).size(), 3u);
}

TEST(ElementTree, KeysDependOnPathNotCreationOrder) {
    const Scene s = shapesScene();
    ElementTree a(s), b(s);
    a.subdivide(0);
    a.subdivide(1);
    b.subdivide(1);
    b.subdivide(0);
    std::set<std::uint64_t> ka, kb;
    for (int e = 0; e < a.size(); ++e) ka.insert(a.key(e));
    for (int e = 0; e < b.size(); ++e) kb.insert(b.key(e));
    EXPECT_EQ(ka.size(), std::size_t(a.size()));  // unique
    EXPECT_EQ(ka, kb);
}

TEST(ElementTree, LocateFindsTheContainingLeaf) {
    const Scene s = shapesScene();
    ElementTree t(s);
    t.subdivide(0);
    t.subdivide(t.firstChild(0) + 2);
    for (const Vec3& x :
         {Vec3(0.2, 0.2, 0), Vec3(1.9, 0.2, 0), Vec3(1.6, 0.9, 0), Vec3(0.1, 1.3, 0)}) {
        const int e = t.locate(0, x);
        EXPECT_TRUE(t.isLeaf(e));
        EXPECT_TRUE(pointInConvex2d(t.polygon2d(e), s.patches[0].frame.toLocal(x), 1e-12));
    }
}

namespace {

/// The smallest distance of q inside convex `poly` (counter-clockwise) from
/// its edge lines: positive strictly inside, about 0 on the boundary.
double depthInside(std::span<const Vec2> poly, Vec2 q) {
    double m = kInf;
    for (std::size_t i = 0; i < poly.size(); ++i) {
        const Vec2 a = poly[i], b = poly[(i + 1) % poly.size()];
        m = std::min(m, cross2(b - a, q - a) / glm::length(b - a));
    }
    return m;
}

}  // namespace

// A floor of 10 x 10 under the shadow lines of boxes: 1,600 short and 500
// long segments, nearly parallel, fanning out from a point beyond the patch
// (the shadow sides of boxes seen from one light, most significant, i.e.
// longest, first), and 400 short segments in every direction. Split one by
// one in that order the lines make a chain as deep as they are many; the
// balanced autopartition must stay logarithmic in the segment count, and
// every leaf must still lie on one side of every segment: each segment's
// interior points lie on the boundary of the leaf that holds them.
TEST(ElementTree, ManySegmentsSplitToLogarithmicDepthWithoutStraddling) {
    Scene s;
    s.materials.push_back(Material{"white", Color(0.5), Color(0.0)});
    s.addPatch({{0, 0, 0}, {10, 0, 0}, {10, 10, 0}, {0, 10, 0}}, 0);
    ElementTree t(s);
    const Frame& f = s.patches[0].frame;
    std::vector<std::array<Vec2, 2>> segs;
    std::uint64_t state = 12345;
    auto uniform = [&] {
        state = state * 6364136223846793005ULL + 1442695040888963407ULL;
        return double(state >> 11) * 0x1.0p-53;
    };
    const Vec3 apex(5.0, -40.0, 0.0);
    for (int i = 0; i < 1600; ++i) {
        // A box edge at (x, y) casts a shadow line away from the apex.
        const Vec3 a(0.3 + 9.4 * uniform(), 0.3 + 9.0 * uniform(), 0.0);
        const Vec3 dir = glm::normalize(a - apex);
        const double len = 0.05 + 0.3 * uniform();
        const Vec3 b = a + len * dir;
        segs.push_back({f.toLocal(a), f.toLocal(b)});
    }
    // The long edges of the shadows (a row of boxes along x): they run
    // across most of the floor, longer the farther right, so the order by
    // significance is also an order in space.
    for (int i = 0; i < 500; ++i) {
        const Vec3 a(0.5 + 9.0 * (i + 0.5 * uniform()) / 500.0, 0.2, 0.0);
        const Vec3 dir = glm::normalize(a - apex);
        const Vec3 b = a + (4.0 + 5.0 * i / 500.0) * dir;
        segs.push_back({f.toLocal(a), f.toLocal(b)});
    }
    for (int i = 0; i < 400; ++i) {
        const Vec3 a(10.0 * uniform(), 10.0 * uniform(), 0.0);
        const double th = 2.0 * kPi * uniform(), len = 0.02 + 0.2 * uniform();
        const Vec3 b = glm::clamp(a + len * Vec3(std::cos(th), std::sin(th), 0.0), Vec3(0.0),
                                  Vec3(10.0));
        segs.push_back({f.toLocal(a), f.toLocal(b)});
    }
    std::stable_sort(segs.begin(), segs.end(), [](const auto& x, const auto& y) {
        return glm::length(x[1] - x[0]) > glm::length(y[1] - y[0]);
    });
    const int splits = t.splitAlongSegments(0, segs);
    EXPECT_EQ(t.bspDepthLimited(), 0);
    // Every segment cuts at least once; a BSP of n segments in the plane
    // needs O(n log n) pieces (Paterson and Yao 1990).
    EXPECT_GE(splits, 2500);
    EXPECT_LE(splits, int(2500 * std::log2(2500.0)));
    // log2(2500) = 11.3: a balanced tree with a few levels spent on
    // unbalanced nodes; the ordered insertion reaches hundreds.
    EXPECT_LE(t.maxLevel(), 40);
    double area = 0.0;
    for (const int e : t.patchLeaves(0)) area += t.area(e);
    EXPECT_NEAR(area, 100.0, 1e-9);
    int straddling = 0;
    for (const auto& sg : segs)
        for (int k = 1; k < 16; ++k) {
            const Vec2 q = sg[0] + (k / 16.0) * (sg[1] - sg[0]);
            const int leaf = t.locate(0, f.toWorld(q));
            if (depthInside(t.polygon2d(leaf), q) > 1e-7) ++straddling;
        }
    EXPECT_EQ(straddling, 0);
}
