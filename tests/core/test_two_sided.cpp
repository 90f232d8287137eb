// Two-sided surfaces split into two one-sided patches back to back: the
// split itself, visibility that treats the pair as one surface and reports
// the side a ray meets, the loader's default and mesh.vtp's side array.
#include "temp_files.h"

#include <hrad/core/scene_file.h>
#include <hrad/core/solution.h>
#include <hrad/core/two_sided.h>
#include <hrad/core/visibility.h>

#include <gtest/gtest.h>

using namespace hrad;

namespace {

/// A floor (one-sided, up) at z = 0 and a two-sided unit sheet at z = 1 over
/// it, normal up, with a one-sided lamp facing down at z = 2.
Scene sheetScene() {
    Scene s;
    s.materials.push_back(Material{"floor", Color(0.5), Color(0.0)});
    s.materials.push_back(Material{"sheet", Color(0.4), Color(0.0), true});
    s.materials.push_back(Material{"lamp", Color(0.0), Color(1.0)});
    s.groups.push_back("sheet");
    s.addPatch({{-1, -1, 0}, {2, -1, 0}, {2, 2, 0}, {-1, 2, 0}}, 0);
    s.addPatch({{0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}}, 1, 0);
    s.patches[1].sourceLine = 7;
    s.addPatch({{0, 0, 2}, {0, 1, 2}, {1, 1, 2}, {1, 0, 2}}, 2);
    return s;
}

}  // namespace

TEST(TwoSided, SplitAddsTheBackAfterAllPatches) {
    Scene s = sheetScene();
    EXPECT_EQ(splitTwoSidedSurfaces(s), 1);
    ASSERT_EQ(s.patches.size(), 4u);
    const Patch &front = s.patches[1], &back = s.patches[3];
    EXPECT_EQ(front.twin, 3);
    EXPECT_EQ(back.twin, 1);
    EXPECT_FALSE(front.back);
    EXPECT_TRUE(back.back);
    EXPECT_EQ(s.patches[0].twin, -1);
    EXPECT_EQ(s.patches[2].twin, -1);
    EXPECT_EQ(back.normal(), -front.normal());
    EXPECT_EQ(back.vertices[0], front.vertices[0]);  // the same frame origin
    EXPECT_DOUBLE_EQ(back.area, front.area);
    EXPECT_NEAR(glm::length(back.centroid - front.centroid), 0.0, 1e-15);
    EXPECT_EQ(back.material, front.material);
    EXPECT_EQ(back.group, 0);
    EXPECT_EQ(back.sourceLine, 7);
    for (const Material& m : s.materials) EXPECT_FALSE(m.twoSided) << m.name;
    EXPECT_EQ(surfaceOf(s, 3), 1);
    EXPECT_EQ(surfaceOf(s, 1), 1);
    EXPECT_EQ(surfaceOf(s, 0), 0);
    // Split once: a second call finds nothing two-sided.
    EXPECT_EQ(splitTwoSidedSurfaces(s), 0);
    EXPECT_EQ(s.patches.size(), 4u);
}

TEST(TwoSided, RaysMeetTheSideTheyFace) {
    Scene s = sheetScene();
    splitTwoSidedSurfaces(s);
    const Visibility vis(s);
    // From the floor upwards the sheet's back is hit, from the lamp downwards its front.
    const RayHit up = vis.intersect({0.5, 0.5, 0}, {0, 0, 1}, 0);
    EXPECT_EQ(up.patch, 3);
    EXPECT_NEAR(up.t, 1.0, 1e-12);
    EXPECT_EQ(vis.intersect({0.5, 0.5, 2}, {0, 0, -1}, 2).patch, 1);
    // A ray leaving either side never meets the other.
    EXPECT_EQ(vis.intersect({0.5, 0.5, 1}, {0, 0, 1}, 3).patch, 2);
    EXPECT_EQ(vis.intersect({0.5, 0.5, 1}, {0, 0, -1}, 1).patch, 0);
    EXPECT_EQ(vis.intersect({0.5, 0.5, 1 + 1e-7}, {0.1, 0, 1}, 1).patch, 2);
    // Shadow rays: the sheet blocks the floor from the lamp, and neither of
    // its sides blocks a ray that starts on the other.
    EXPECT_TRUE(vis.occluded({{0.5, 0.5, 0}, {0.5, 0.5, 2}, 0, 2}));
    EXPECT_FALSE(vis.occluded({{0.5, 0.5, 1}, {0.5, 0.5, 2}, 3, 2}));
    EXPECT_FALSE(vis.occluded({{0.5, 0.5, 1}, {0.5, 0.5, 2}, 1, 2}));
    EXPECT_FALSE(vis.occluded({{0.5, 0.5, 1}, {0.7, 0.3, 0}, 1, 0}));
    EXPECT_FALSE(vis.occluded({{0.5, 0.5, 1}, {0.7, 0.3, 0}, 3, 0}));
    EXPECT_FALSE(vis.occluded({{0.2, 0.5, 1}, {0.9, 0.1, 1}, 1, 3}));  // in the sheet's plane
}

TEST(TwoSided, MeshArraysNameTheSide) {
    Scene s = sheetScene();
    splitTwoSidedSurfaces(s);
    MeshSolution sol;
    for (int p = 0; p < 4; ++p) {
        std::vector<std::uint32_t> ids;
        for (const Vec3& v : s.patches[p].vertices) {
            ids.push_back(std::uint32_t(sol.vertices.size()));
            sol.vertices.push_back(v);
        }
        sol.addElement(ids, p, 0, Color(double(p)));
    }
    const PolyData pd = toPolyData(s, sol);
    const DataArray* side = nullptr;
    for (const DataArray& a : pd.cellData)
        if (a.name == "side") side = &a;
    ASSERT_NE(side, nullptr);
    EXPECT_EQ(side->values, (std::vector<double>{0, 0, 0, 1}));
}

class TwoSidedFiles : public test_files::TempFiles {};

TEST_F(TwoSidedFiles, LoadingSplitsUnlessTheDeclarationIsAsked) {
    const auto obj = write("sheet.obj",
                           "mtllib sheet.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nusemtl thin\n"
                           "f 1 2 3 4\n");
    write("sheet.mtl", "newmtl thin\nKd 0.5 0.5 0.5\n");
    const auto toml =
        write("sheet.toml", "[[mesh]]\nfile = \"sheet.obj\"\n[materials.thin]\ntwo_sided = true\n");
    const SceneSource split = loadSceneSource(toml.string());
    ASSERT_EQ(split.scene.patches.size(), 2u);
    EXPECT_EQ(split.scene.patches[1].twin, 0);
    EXPECT_FALSE(split.scene.materials[0].twoSided);
    SceneLoadOptions declared;
    declared.splitSides = false;
    const SceneSource kept = loadSceneSource(toml.string(), declared);
    ASSERT_EQ(kept.scene.patches.size(), 1u);
    EXPECT_TRUE(kept.scene.materials[0].twoSided);
    EXPECT_EQ(loadSceneSource(obj.string()).scene.patches.size(), 1u);  // one-sided as MTL says
}
