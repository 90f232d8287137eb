// Coplanar overlaps and T-junctions in the input are found, counted once,
// located by file and line, and reported as warnings; clean scenes report none.
#include <hrad/core/builtin_scenes.h>
#include <hrad/core/obj_loader.h>
#include <hrad/core/scene_checks.h>
#include <hrad/core/scene_file.h>

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

using namespace hrad;

namespace {

std::vector<Vec3> rect(double x0, double y0, double x1, double y1, double z, bool up = true) {
    std::vector<Vec3> v = {{x0, y0, z}, {x1, y0, z}, {x1, y1, z}, {x0, y1, z}};
    if (!up) std::reverse(v.begin(), v.end());
    return v;
}

Scene withMaterial() {
    Scene s;
    s.materials.push_back(Material{"white", Color(0.5), Color(0.0)});
    return s;
}

}  // namespace

TEST(SceneChecks, CleanScenesReportNothing) {
    for (const Scene& s : {builtinScene("furnace"), [] {
                               // A plane tiled by squares sharing whole edges.
                               Scene t = withMaterial();
                               for (int i = 0; i < 4; ++i)
                                   for (int j = 0; j < 4; ++j)
                                       t.addPatch(rect(i, j, i + 1, j + 1, 0), 0);
                               return t;
                           }()}) {
        const SceneGeometryReport r = checkSceneGeometry(s);
        EXPECT_EQ(r.coplanarOverlaps, 0u);
        EXPECT_EQ(r.tJunctions, 0u);
    }
}

TEST(SceneChecks, CoplanarOverlapsSameFacingOnly) {
    Scene s = withMaterial();
    s.addPatch(rect(0, 0, 2, 2, 0), 0);
    s.addPatch(rect(1, 1, 3, 3, 0), 0);              // overlaps the first
    s.addPatch(rect(0, 0, 2, 2, 0, false), 0);       // back to back with it: a two-sided sheet
    s.addPatch(rect(3, 0, 4, 1, 0), 0);              // touches the second at a corner only
    s.addPatch(rect(0, 0, 2, 2, 1e-3), 0);           // parallel, another plane
    s.addPatch(rect(10, 10, 11, 11, 0), 0);          // far away, same plane
    s.addPatch(rect(10.5, 10.5, 10.7, 10.7, 0), 0);  // inside the previous one
    const SceneGeometryReport r = checkSceneGeometry(s);
    EXPECT_EQ(r.coplanarOverlaps, 2u);
    ASSERT_EQ(r.overlapExamples.size(), 2u);
    EXPECT_EQ(r.tJunctions, 0u) << "corners meet corners or lie inside faces, not on edges";
}

TEST(SceneChecks, TJunctionCountedOncePerVertexAndEdge) {
    Scene s = withMaterial();
    s.addPatch(rect(0, 0, 2, 1, 0), 0);
    s.addPatch(rect(2, 0, 3, 0.5, 0), 0);  // (2, 0.5) is inside the first one's right edge,
    s.addPatch(rect(2, 0.5, 3, 1, 0), 0);  // a corner of both of these
    const SceneGeometryReport r = checkSceneGeometry(s);
    EXPECT_EQ(r.tJunctions, 1u);
    ASSERT_EQ(r.tJunctionExamples.size(), 1u);
    EXPECT_EQ(r.tJunctionExamples[0].patchB, 0);
    EXPECT_NEAR(glm::length(r.tJunctionExamples[0].where - Vec3(2, 0.5, 0)), 0.0, 1e-12);
    EXPECT_EQ(r.coplanarOverlaps, 0u);

    // Across a crease, and within the tolerance of the edge (1e-7 of the diameter).
    Scene c = withMaterial();
    c.addPatch(rect(0, 0, 2, 1, 0), 0);
    c.addPatch({{1, 1e-9, 0}, {1, 0, 1}, {2, 0, 1}}, 0);  // a wall whose corner touches mid-edge
    EXPECT_EQ(checkSceneGeometry(c).tJunctions, 1u);
    Scene far = withMaterial();
    far.addPatch(rect(0, 0, 2, 1, 0), 0);
    far.addPatch({{1, -1e-3, 0}, {1, -1e-3, 1}, {2, -1e-3, 1}}, 0);  // clear of the edge
    EXPECT_EQ(checkSceneGeometry(far).tJunctions, 0u);
}

TEST(SceneChecks, LargeGridWithOneDefectOfEach) {
    // 80 x 80 tiles: an all-pairs check would make 20 million tests.
    Scene s = withMaterial();
    const int n = 80;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) s.addPatch(rect(i, j, i + 1, j + 1, 0), 0);
    s.addPatch(rect(5.25, 5.25, 5.75, 5.75, 0), 0);  // overlaps one tile
    s.addPatch({{20, 0, 0}, {20.5, 0, 0}, {20.5, -1, 0}, {20, -1, 0}},
               0);  // hangs below: T at (20.5, 0)
    const SceneGeometryReport r = checkSceneGeometry(s);
    EXPECT_EQ(r.coplanarOverlaps, 1u);
    EXPECT_EQ(r.tJunctions, 1u);
}

TEST(SceneChecks, WarningsNameFileAndLine) {
    const auto dir = std::filesystem::temp_directory_path() /
                     ("hrad-scene-checks-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    const auto obj = dir / "defects.obj";
    std::ofstream(obj) << "v 0 0 0\nv 2 0 0\nv 2 1 0\nv 0 1 0\n"      // 1-4
                          "v 3 0 0\nv 3 0.5 0\nv 2 0.5 0\nv 3 1 0\n"  // 5-8
                          "v 0.5 0.2 0\nv 1.5 0.2 0\nv 1.5 0.8 0\nv 0.5 0.8 0\n"
                          "v 0 0 5\nv 0 1 5\nv 1 1 5\n"
                          "f 1 2 3 4\n"     // line 16
                          "f 2 5 6 7\n"     // line 17: (2, 0.5) is inside the edge 2-3
                          "f 7 6 8 3\n"     // line 18
                          "f 9 10 11 12\n"  // line 19: inside face 16, facing the same way
                          "f 13 14 15\n";   // line 20: a triangle elsewhere
    const SceneSource src = loadSceneSource(obj.string());
    std::string overlap, tj;
    for (const std::string& w : src.scene.warnings) {
        if (w.find("overlap") != std::string::npos) overlap = w;
        if (w.find("T-junction") != std::string::npos) tj = w;
    }
    EXPECT_NE(overlap.find("1 pair"), std::string::npos) << overlap;
    // Loading cuts the overlap out of the larger (cutCoplanarOverlaps).
    EXPECT_NE(overlap.find("defects.obj:16 cut by "), std::string::npos) << overlap;
    EXPECT_NE(overlap.find("defects.obj:19"), std::string::npos) << overlap;
    // (2, 0.5) on an edge of a piece of 16, and the corners of 19 on the
    // edges of the pieces around it, and a piece's corner (2, 0.2) on the
    // edge of 17.
    EXPECT_NE(tj.find("6 T-junction"), std::string::npos) << tj;
    EXPECT_NE(tj.find("on an edge of "), std::string::npos) << tj;
    EXPECT_NE(tj.find("defects.obj:16"), std::string::npos) << tj;
    std::filesystem::remove_all(dir);
}

// Coincident duplicates (the same vertex loop, facing the same way), as a
// file included twice at one place gives: found, counted apart from
// overlaps, and removed keeping the first.
TEST(SceneChecksDuplicates, SameLoopSameFacingOnly) {
    Scene s;
    s.materials.push_back(Material{"white", Color(0.5), Color(0.0)});
    s.materials.push_back(Material{"grey", Color(0.3), Color(0.0)});
    const std::vector<Vec3> q = {{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {0, 1, 0}};
    s.addPatch(q, 0);
    s.addPatch({q[2], q[3], q[0], q[1]}, 0);  // the same loop from another vertex
    s.addPatch({q[3], q[2], q[1], q[0]}, 0);  // back to back: a two-sided sheet, legal
    s.addPatch({{0, 0, 1e-3}, {2, 0, 1e-3}, {2, 1, 1e-3}, {0, 1, 1e-3}}, 0);  // parallel
    s.addPatch(q, 1);                                                         // other material
    s.addPatch({{0, 0, 0}, {2, 0, 0}, {2, 1, 0}}, 0);  // half of it: an overlap
    const auto pairs = findCoincidentDuplicates(s);
    ASSERT_EQ(pairs.size(), 2u);
    EXPECT_EQ(pairs[0], std::make_pair(0, 1));
    EXPECT_EQ(pairs[1], std::make_pair(0, 4));
    const SceneGeometryReport r = checkSceneGeometry(s);
    EXPECT_EQ(r.coincidentDuplicates, 2u);
    EXPECT_EQ(r.coplanarOverlaps, 3u) << "the half with the first, the second and the fifth";
    EXPECT_EQ(removeCoincidentDuplicates(s), 2u);
    ASSERT_EQ(s.patches.size(), 4u);
    EXPECT_EQ(s.patches[1].vertices.front(), q[3]);  // the back-to-back sheet stays
    ASSERT_FALSE(s.warnings.empty());
    EXPECT_NE(s.warnings.back().find("1 of them had another material"), std::string::npos)
        << s.warnings.back();
}
