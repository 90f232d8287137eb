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
