#include <hrad/core/builtin_scenes.h>
#include <hrad/core/obj_loader.h>
#include <hrad/core/scene_file.h>

#include <gtest/gtest.h>

using namespace hrad;

TEST(CornellBox, PublishedGeometry) {
    const Scene s = builtinScene("cornell");
    // 3 quad walls, the left wall as two triangles, ceiling as 4 quads, light, 2 blocks x 5 faces.
    EXPECT_EQ(s.patches.size(), 3u + 2u + 4u + 1u + 10u);
    double floorArea = 0, lightArea = 0;
    for (const Patch& p : s.patches) {
        const std::string& g = s.groups[p.group];
        if (g == "floor") floorArea += p.area;
        if (g == "light") lightArea += p.area;
    }
    // Floor: the published quadrilateral (552.8 / 549.6 wide, 559.2 deep).
    EXPECT_NEAR(floorArea, 0.5 * (552.8 + 549.6) * 559.2, 1e-6);
    EXPECT_NEAR(lightArea, 130.0 * 105.0, 1e-9);
    EXPECT_TRUE(s.hasEmitter());
    EXPECT_TRUE(s.camera.has_value());
}

TEST(CornellBox, NormalsFaceTheRoom) {
    const Scene s = builtinScene("cornell");
    const Vec3 inside(278, 1, 100);  // a floor-level point in front of both blocks
    for (const Patch& p : s.patches) {
        const std::string& g = s.groups[p.group];
        if (g.find("block") != std::string::npos) continue;
        EXPECT_GT(glm::dot(p.normal(), Vec3(278, 274, 280) - p.centroid), 0) << g;
    }
    (void)inside;
    // Block faces point away from the block's own centre.
    for (const char* block : {"short_block", "tall_block"}) {
        Vec3 c(0.0);
        int n = 0;
        for (const Patch& p : s.patches)
            if (s.groups[p.group] == block) c += p.centroid, ++n;
        c /= double(n);
        for (const Patch& p : s.patches)
            if (s.groups[p.group] == block) {
                EXPECT_GT(glm::dot(p.normal(), p.centroid - c), 0);
            }
    }
}

TEST(CornellBox, BuiltinEqualsShippedFile) {
    const Scene a = builtinScene("cornell");
    Scene b;
    loadObj(std::string(HRAD_SCENES) + "/cornell_box.obj", b);
    ASSERT_EQ(a.patches.size(), b.patches.size());
    for (std::size_t i = 0; i < a.patches.size(); ++i) {
        EXPECT_EQ(a.patches[i].vertices, b.patches[i].vertices);
        EXPECT_EQ(a.material(a.patches[i]).reflectance, b.material(b.patches[i]).reflectance);
    }
    const SceneSource t = loadSceneSource(std::string(HRAD_SCENES) + "/cornell_box.toml");
    EXPECT_EQ(t.scene.patches.size(), a.patches.size());
    ASSERT_TRUE(t.scene.camera.has_value());
    EXPECT_NEAR(t.scene.camera->verticalFovDeg, a.camera->verticalFovDeg, 1e-3);
}

TEST(Furnace, ClosedCubeInward) {
    const Scene s = furnaceScene(2.0);
    ASSERT_EQ(s.patches.size(), 6u);
    for (const Patch& p : s.patches) {
        EXPECT_NEAR(p.area, 4.0, 1e-12);
        EXPECT_GT(glm::dot(p.normal(), Vec3(1.0) - p.centroid), 0);
    }
    EXPECT_NEAR(s.emittedPower().x, 6 * 4.0 * 1.0, 1e-12);
}

TEST(Patch, FrameIsOrthonormalAndLocalRoundTrips) {
    Scene s;
    s.materials.push_back(Material{"m", Color(0.5)});
    const int id = s.addPatch({{1, 2, 3}, {4, 2, 3}, {4, 5, 7}}, 0);
    const Patch& p = s.patches[id];
    EXPECT_NEAR(glm::dot(p.frame.u, p.frame.v), 0, 1e-15);
    EXPECT_NEAR(glm::length(p.frame.n), 1, 1e-15);
    for (std::size_t k = 0; k < p.vertices.size(); ++k)
        EXPECT_NEAR(glm::length(p.frame.toWorld(p.local[k]) - p.vertices[k]), 0, 1e-12);
    EXPECT_NEAR(p.area, 0.5 * 3 * 5, 1e-12);
}

TEST(Polygon, TriangulateConcave) {
    // An L shape: area 3.
    const std::vector<Vec2> l{{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}};
    EXPECT_FALSE(isConvex2d(l));
    const auto tris = triangulate2d(l);
    ASSERT_EQ(tris.size(), 4u);
    double a = 0;
    for (const auto& t : tris) {
        const double ta = 0.5 * cross2(l[t[1]] - l[t[0]], l[t[2]] - l[t[0]]);
        EXPECT_GT(ta, 0);
        a += ta;
    }
    EXPECT_NEAR(a, 3.0, 1e-12);
}

TEST(ObjLoader, ConcavePolygonIsTriangulated) {
    Scene s;
    parseMtl("newmtl w\nKd 0.5 0.5 0.5\nKe 1 1 1\n", "m.mtl", s);
    parseObj("v 0 0 0\nv 2 0 0\nv 2 1 0\nv 1 1 0\nv 1 2 0\nv 0 2 0\nusemtl w\nf 1 2 3 4 5 6\n",
             "l.obj", {}, s);
    ASSERT_EQ(s.patches.size(), 4u);
    double a = 0;
    for (const Patch& p : s.patches) {
        a += p.area;
        EXPECT_GT(p.normal().z, 0.99);
        EXPECT_EQ(p.sourceLine, 8);
    }
    EXPECT_NEAR(a, 3.0, 1e-12);
}

TEST(ObjLoader, NonPlanarPolygonIsSplitWithWarning) {
    Scene s;
    parseMtl("newmtl w\nKd 0.5 0.5 0.5\nKe 1 1 1\n", "m.mtl", s);
    parseObj("v 0 0 0\nv 1 0 0\nv 1 1 0.2\nv 0 1 0\nusemtl w\nf 1 2 3 4\n", "np.obj", {}, s);
    EXPECT_EQ(s.patches.size(), 2u);
    ASSERT_FALSE(s.warnings.empty());
    EXPECT_NE(s.warnings[0].find("np.obj:6"), std::string::npos);
    EXPECT_NE(s.warnings[0].find("not planar"), std::string::npos);
}

TEST(ObjLoader, NoEmitterIsAWarning) {
    Scene s;
    parseMtl("newmtl w\nKd 0.5 0.5 0.5\n", "m.mtl", s);
    parseObj("v 0 0 0\nv 1 0 0\nv 1 1 0\nusemtl w\nf 1 2 3\n", "dark.obj", {}, s);
    validateScene(s);
    ASSERT_FALSE(s.warnings.empty());
    EXPECT_NE(s.warnings.back().find("no emitter"), std::string::npos);
}

TEST(ObjLoader, NegativeIndicesAndSlashes) {
    Scene s;
    parseMtl("newmtl w\nKd 0.5 0.5 0.5\n", "m.mtl", s);
    parseObj("v 0 0 0\nv 1 0 0\nv 1 1 0\nvt 0 0\nvn 0 0 1\nusemtl w\nf -3/1/1 -2/1/1 -1/1/1\n",
             "neg.obj", {}, s);
    ASSERT_EQ(s.patches.size(), 1u);
    EXPECT_NEAR(s.patches[0].area, 0.5, 1e-15);
}

TEST(SceneScale, MillimetresAndMetresAgree) {
    Scene mm = builtinScene("cornell");
    Scene m = mm;
    scaleScene(m, 1e-3);
    EXPECT_NEAR(m.diameter() * 1e3, mm.diameter(), 1e-9 * mm.diameter());
    for (std::size_t i = 0; i < mm.patches.size(); ++i)
        EXPECT_NEAR(m.patches[i].area * 1e6, mm.patches[i].area, 1e-9 * mm.patches[i].area);
}
