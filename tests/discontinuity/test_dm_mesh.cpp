// The discontinuity mesh is conforming: every segment is a union of mesh
// edges, no vertex lies inside another triangle's edge, and each patch's
// triangles cover exactly the patch.
#include <hrad/core/builtin_scenes.h>
#include <hrad/core/error.h>
#include <hrad/discontinuity/discontinuity.h>
#include <hrad/discontinuity/dm_mesh.h>
#include <hrad/discontinuity/dm_output.h>

#include "dm_checks.h"

#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <cmath>
#include <cstdio>

using namespace hrad;
using namespace hrad::dm;

namespace {

/// Floor, a unit emitter at z = 4, a rotated square occluder at z = 2 and an
/// axis-aligned box standing on the floor (its bottom edges are contacts,
/// its vertices lie on the floor's contact lines).
Scene lightBoxScene() {
    Scene s;
    s.materials.push_back(Material{"white", Color(0.5), Color(0.0)});
    s.materials.push_back(Material{"light", Color(0.0), Color(1.0)});
    s.addPatch(square(0, 0, 0, 3, 0, true), 0);
    s.addPatch(square(0, 0, 4, 0.5, 0, false), 1);
    s.addPatch(square(0.2, 0.1, 2, 0.4, 0.5, false), 0);
    const Vec3 c[8] = {{1, -1, 0}, {2, -1, 0}, {2, 1, 0}, {1, 1, 0},
                       {1, -1, 1}, {2, -1, 1}, {2, 1, 1}, {1, 1, 1}};
    const int faces[5][4] = {{4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
    for (const auto& f : faces) s.addPatch({c[f[0]], c[f[1]], c[f[2]], c[f[3]]}, 0);
    return s;
}

}  // namespace

TEST(DisplayMesh, LightAndBoxSceneIsConforming) {
    const Scene scene = lightBoxScene();
    const DiscontinuitySet set = computeDiscontinuities(scene);
    EXPECT_GE(set.stats.segmentsByOrder[0], 4);
    EXPECT_GT(set.stats.segmentsByOrder[2], 0);
    const DisplayMesh m = buildDisplayMesh(scene, set);
    EXPECT_EQ(m.stats.segmentsSkipped, 0);
    EXPECT_GT(m.stats.conformingPoints, 0);  // box corners and shadow lines on the contact lines
    expectConforming(scene, set, m, 1e-7 * scene.diameter());
}

TEST(DisplayMesh, RefinedMeshIsConforming) {
    const Scene scene = lightBoxScene();
    const DiscontinuitySet set = computeDiscontinuities(scene);
    DisplayMeshOptions opt;
    opt.refineSize = 0.05;
    const DisplayMesh m = buildDisplayMesh(scene, set, opt);
    const DisplayMesh coarse = buildDisplayMesh(scene, set);
    EXPECT_GT(m.triangles.size(), 2 * coarse.triangles.size());
    expectConforming(scene, set, m, 1e-7 * scene.diameter());
}

TEST(DisplayMesh, CrossingTouchingAndOverlappingSegments) {
    Scene scene;
    scene.materials.push_back(Material{"white", Color(0.5), Color(0.0)});
    const int p = scene.addPatch(square(0, 0, 0, 1, 0.2, true), 0);
    const Patch& patch = scene.patches[p];
    DiscontinuitySet set;
    set.perPatch.resize(1);
    auto add = [&](Vec2 a, Vec2 b) { set.perPatch[0].push_back(segmentOn(scene, p, a, b)); };
    const Vec2 c = 0.5 * (patch.local[0] + patch.local[2]);  // the centre
    const Vec2 e01 = 0.5 * (patch.local[0] + patch.local[1]);
    add(patch.local[0], patch.local[2]);  // diagonal through the centre
    add(patch.local[1], patch.local[3]);  // crossing it at the centre
    add(c, e01);                          // meeting both at the centre, ending on the boundary
    add(c, 0.5 * (c + e01));              // overlapping the previous one
    add(0.25 * (3.0 * c + patch.local[0]), 0.25 * (3.0 * c + patch.local[1]));  // touching nothing
    add(c + Vec2(0.1, 0.0), c + Vec2(0.1, 0.0) + 1e-13 * Vec2(1, 1));           // too short
    // Almost on the boundary (within the tolerance) and running along it.
    add(patch.local[1] + 1e-12 * Vec2(1, 0), e01);
    const DisplayMesh m = buildDisplayMesh(scene, set);
    EXPECT_EQ(m.stats.segmentsSkipped, 1);
    set.perPatch[0].erase(set.perPatch[0].begin() + 5);
    expectConforming(scene, set, m, 1e-9 * scene.diameter());
}

TEST(DisplayMesh, OutputPolyData) {
    const Scene scene = lightBoxScene();
    const DiscontinuitySet set = computeDiscontinuities(scene);
    const DisplayMesh m = buildDisplayMesh(scene, set);
    const PolyData lines = discontinuityPolyData(set);
    EXPECT_TRUE(lines.lines);
    EXPECT_EQ(std::int64_t(lines.cellCount()), set.segmentCount());
    ASSERT_GE(lines.cellData.size(), 4u);
    EXPECT_EQ(lines.cellData[0].name, "order");
    EXPECT_EQ(lines.cellData[1].name, "emitter_id");
    EXPECT_EQ(lines.cellData[2].name, "occluder_id");
    EXPECT_EQ(lines.cellData[3].name, "patch_id");
    const PolyData tris = displayMeshPolyData(m);
    EXPECT_EQ(tris.cellCount(), m.triangles.size());
    EXPECT_EQ(tris.cellData[0].values.size(), m.triangles.size());
}

TEST(DisplayMesh, CornellBox) {
    const Scene scene = builtinScene("cornell");
    const auto t0 = std::chrono::steady_clock::now();
    const DiscontinuitySet set = computeDiscontinuities(scene);
    const DisplayMesh m = buildDisplayMesh(scene, set);
    const double total =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::printf(
        "cornell DM: wedges %lld, segments %lld (D0 %lld, D1 %lld, D2 %lld), segments "
        "%.1f ms; mesh %lld vertices, %lld triangles, %lld conforming points, "
        "skipped %lld, %.1f ms; total %.1f ms\n",
        (long long)set.stats.wedgesBuilt, (long long)set.segmentCount(),
        (long long)set.stats.segmentsByOrder[0], (long long)set.stats.segmentsByOrder[1],
        (long long)set.stats.segmentsByOrder[2], 1e3 * set.stats.seconds,
        (long long)m.stats.vertices, (long long)m.stats.triangles,
        (long long)m.stats.conformingPoints, (long long)m.stats.segmentsSkipped,
        1e3 * m.stats.seconds, 1e3 * total);
    expectConforming(scene, set, m, 1e-7 * scene.diameter());
    DisplayMeshOptions opt;
    opt.refineSize = 0.05;
    const DisplayMesh fine = buildDisplayMesh(scene, set, opt);
    std::printf("cornell DM refined (size 0.05 diameter): %lld triangles, %.1f ms\n",
                (long long)fine.stats.triangles, 1e3 * fine.stats.seconds);
    expectConforming(scene, set, fine, 1e-7 * scene.diameter());
}

TEST(DisplayMesh, TinyRefinementSizeIsRefusedUpFront) {
    const Scene scene = builtinScene("cornell");
    DisplayMeshOptions o;
    o.refineSize = 0.03;
    const double n = estimateRefinedTriangles(scene, o);
    // The Cornell box gives 12,922 triangles at 0.03, discontinuities included.
    EXPECT_GT(n, 3000.0);
    EXPECT_LT(n, 12922.0);
    o.refineSize = 1e-5;
    try {
        buildDisplayMesh(scene, DiscontinuitySet{}, o);
        FAIL() << "accepted";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("above the limit"), std::string::npos) << e.what();
    }
}

TEST(DisplayMesh, SameForAnyThreadCount) {
    // The patches are meshed in parallel: one thread or several give the
    // same vertices and triangles in the same order, with the same counts.
    // A room of boxes, refined, with extra interior points (as the leaf
    // corners of hierarchical-dm), so that every pass has work on many
    // patches: segments, refinement, conforming points from neighbours.
    const Scene scene = roomWithBoxGrid(12);
    const DiscontinuitySet set = computeDiscontinuities(scene);
    DisplayMeshOptions opt;
    opt.refineSize = 0.05;
    opt.extraPoints.assign(scene.patches.size(), {});
    for (std::size_t p = 0; p < scene.patches.size(); ++p) {
        const auto& poly = scene.patches[p].local;
        Vec2 c(0.0);
        for (const Vec2& v : poly) c += v / double(poly.size());
        for (const Vec2& v : poly) opt.extraPoints[p].push_back(c + 0.3 * (v - c));
    }
    auto meshWith = [&](int threads) {
        tbb::task_arena arena(threads);
        DisplayMesh m;
        arena.execute([&] { m = buildDisplayMesh(scene, set, opt); });
        return m;
    };
    const DisplayMesh one = meshWith(1);
    ASSERT_GT(one.stats.conformingPoints, 0);
    ASSERT_GT(one.triangles.size(), 4 * scene.patches.size());
    for (const int threads : {2}) {
        const DisplayMesh many = meshWith(threads);
        EXPECT_EQ(many.vertices, one.vertices) << threads;
        EXPECT_EQ(many.triangles, one.triangles) << threads;
        EXPECT_EQ(many.vertexPatch, one.vertexPatch) << threads;
        EXPECT_EQ(many.patchTriangleBegin, one.patchTriangleBegin) << threads;
        EXPECT_EQ(many.stats.segmentsInserted, one.stats.segmentsInserted) << threads;
        EXPECT_EQ(many.stats.conformingPoints, one.stats.conformingPoints) << threads;
        EXPECT_EQ(many.stats.featureWelds, one.stats.featureWelds) << threads;
    }
    expectConforming(scene, set, one, 1e-7 * scene.diameter());
}
