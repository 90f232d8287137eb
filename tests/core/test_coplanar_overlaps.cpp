// Coplanar polygons facing the same way that overlap are one surface in two
// places: cutCoplanarOverlaps keeps each overlap on one of them (the
// emitter, else the smaller, else the earlier) and cuts it out of the
// other, so that the patches cover the union of the input once.
#include <hrad/core/scene_checks.h>

#include <gtest/gtest.h>

#include <cmath>

#include <vector>

using namespace hrad;

namespace {

std::vector<Vec3> rect(double x0, double y0, double x1, double y1, double z = 0.0) {
    return {{x0, y0, z}, {x1, y0, z}, {x1, y1, z}, {x0, y1, z}};
}

Scene withMaterials() {
    Scene s;
    s.materials.push_back(Material{"white", Color(0.5), Color(0.0)});
    s.materials.push_back(Material{"lamp", Color(0.0), Color(1.0)});
    s.files.push_back("test");
    return s;
}

/// How many patches of the plane z = 0 contain (x, y) in their interior.
int coverage(const Scene& s, double x, double y) {
    int n = 0;
    for (const Patch& p : s.patches)
        if (std::abs(p.centroid.z) < 1e-12 && pointInConvex2d(p.local, p.frame.toLocal(Vec3(x, y, 0.0)), -1e-9)) ++n;
    return n;
}

double totalArea(const Scene& s) {
    double a = 0.0;
    for (const Patch& p : s.patches) a += p.area;
    return a;
}

}  // namespace

TEST(CoplanarOverlaps, EachPointOfTheUnionIsCoveredOnce) {
    Scene s = withMaterials();
    s.addPatch(rect(0, 0, 2, 1), 0);
    s.addPatch(rect(1, 0, 3, 1), 0);          // the same size: the earlier keeps the overlap
    s.addPatch(rect(0.5, 0.25, 2.5, 0.75), 0);  // across both
    s.addPatch(rect(0, 0, 1, 1, 1.0), 0);       // another plane: untouched
    ASSERT_EQ(checkSceneGeometry(s).coplanarOverlaps, 3u);
    EXPECT_EQ(cutCoplanarOverlaps(s), 3u);
    EXPECT_EQ(checkSceneGeometry(s).coplanarOverlaps, 0u);
    // The union: [0, 3] x [0, 1] in z = 0, and the square above.
    EXPECT_NEAR(totalArea(s), 3.0 + 1.0, 1e-12);
    for (double x = 0.03; x < 3.0; x += 0.1)
        for (double y = 0.03; y < 1.0; y += 0.1) EXPECT_EQ(coverage(s, x, y), 1) << x << " " << y;
    // The middle strip is the smallest of the three (area 1): kept whole.
    int whole = 0;
    for (const Patch& p : s.patches) whole += std::abs(p.area - 1.0) < 1e-12 ? 1 : 0;
    EXPECT_GE(whole, 2);  // the strip and the square above
    ASSERT_FALSE(s.warnings.empty());
    EXPECT_NE(s.warnings.back().find("3 pair(s) of coplanar polygons facing the same way overlap"),
              std::string::npos)
        << s.warnings.back();
    EXPECT_NE(s.warnings.back().find("cut out of the other"), std::string::npos);
}

TEST(CoplanarOverlaps, APosterKeepsItsPlaceOnTheWallAndALampItsPlaceInTheCeiling) {
    // A poster on a wall, given after the wall: the smaller keeps the
    // overlap, the wall gets a hole (convex pieces around it).
    Scene s = withMaterials();
    s.addPatch(rect(0, 0, 4, 3), 0);
    s.addPatch(rect(1, 1, 2, 2), 0);
    cutCoplanarOverlaps(s);
    EXPECT_NEAR(totalArea(s), 12.0, 1e-12);
    EXPECT_EQ(coverage(s, 1.5, 1.5), 1);
    EXPECT_EQ(coverage(s, 0.5, 0.5), 1);
    bool poster = false;
    for (const Patch& p : s.patches) poster = poster || std::abs(p.area - 1.0) < 1e-12;
    EXPECT_TRUE(poster);
    // A lamp larger than the ceiling tile it is flush with: the emitter keeps it.
    Scene c = withMaterials();
    c.addPatch(rect(0, 0, 1, 1), 0);
    c.addPatch(rect(-0.5, -0.5, 1.5, 1.5), 1);
    cutCoplanarOverlaps(c);
    ASSERT_EQ(c.patches.size(), 1u) << "the tile lies wholly under the lamp";
    EXPECT_EQ(c.patches[0].material, 1);
    EXPECT_NEAR(c.patches[0].area, 4.0, 1e-12);
}

TEST(CoplanarOverlaps, TouchingAndBackToBackPolygonsAreLeftAlone) {
    Scene s = withMaterials();
    s.addPatch(rect(0, 0, 1, 1), 0);
    s.addPatch(rect(1, 0, 2, 1), 0);  // shares an edge
    const std::vector<Vec3> q = rect(0.2, 0.2, 0.8, 0.8);
    s.addPatch({q[3], q[2], q[1], q[0]}, 0);  // back to back with the first: a two-sided sheet
    EXPECT_EQ(cutCoplanarOverlaps(s), 0u);
    EXPECT_EQ(s.patches.size(), 3u);
    EXPECT_TRUE(s.warnings.empty());
}
