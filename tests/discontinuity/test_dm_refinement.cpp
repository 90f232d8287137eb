// Delaunay refinement of the display mesh ends on segments that nearly touch:
// the floor of the classic corridor scene (MGF) has 669 discontinuity
// segments, many near-parallel and a rounding error apart, and CGAL's
// refinement split them against each other down to that distance without
// end.
#include <hrad/discontinuity/dm_mesh.h>

#include "dm_checks.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

using namespace hrad;
using namespace hrad::dm;

namespace {

/// A unit square with two segments 0.8 long, the second `gap` above the
/// first at one end and 2 gap at the other.
struct NearParallel {
    Scene scene;
    DiscontinuitySet set;
    explicit NearParallel(double gap) {
        scene.materials.push_back(Material{"white", Color(0.5), Color(0.0)});
        const int p = scene.addPatch({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, 0);
        set.perPatch.resize(1);
        const Frame& f = scene.patches[p].frame;
        auto add = [&](Vec3 a, Vec3 b) {
            set.perPatch[0].push_back(segmentOn(scene, p, f.toLocal(a), f.toLocal(b)));
        };
        add({0.1, 0.5, 0}, {0.9, 0.5, 0});
        add({0.1, 0.5 + gap, 0}, {0.9, 0.5 + 2 * gap, 0});
    }
};

DisplayMeshOptions refined() {
    DisplayMeshOptions o;
    o.refineSize = 0.05;
    return o;
}

}  // namespace

TEST(DisplayMeshRefinement, NearParallelSegmentsDoNotSplitEachOtherToTheirGap) {
    // The gap is 7 times the welding tolerance (1e-7 of the diameter), so
    // both segments stay. Without the size floor CGAL's refinement gives
    // 1.5k vertices at a gap of 1e-3, 12.7k at 1e-4, 123k at 1e-5: the count
    // grows as one over the gap.
    const NearParallel wide(1e-3), narrow(1e-6);
    const DisplayMesh a = buildDisplayMesh(wide.scene, wide.set, refined());
    const DisplayMesh b = buildDisplayMesh(narrow.scene, narrow.set, refined());
    EXPECT_EQ(b.stats.segmentsInserted, 2);
    EXPECT_LT(b.stats.vertices, 2 * a.stats.vertices);
    expectConforming(narrow.scene, narrow.set, b, 1e-7 * narrow.scene.diameter());
}

TEST(DisplayMeshRefinement, SizeBoundHoldsAwayFromTheSegments) {
    // The floor stops refinement near the segments only: every triangle
    // whose vertices are all further than 0.1 from both segments meets the
    // size bound of 0.05 of the diameter.
    const NearParallel s(1e-6);
    const DisplayMesh m = buildDisplayMesh(s.scene, s.set, refined());
    const double bound = 0.05 * s.scene.diameter();
    int far = 0;
    for (const auto& t : m.triangles) {
        bool away = true;
        for (int c : t) away = away && std::abs(m.local[c].y - 0.5) > 0.1;
        if (!away) continue;
        ++far;
        for (int e = 0; e < 3; ++e)
            EXPECT_LE(glm::length(m.vertices[t[e]] - m.vertices[t[(e + 1) % 3]]),
                      bound * (1 + 1e-9));
    }
    EXPECT_GT(far, 100);
}

TEST(DisplayMeshRefinement, AStripNarrowerThanTheFloorIsRefinedForSizeOnly) {
    // A strip 2 mm wide and 0.4 long beside a unit square (a frame along a
    // panel), below the floor (1/16 of the size bound, 4.4 mm here): its
    // triangles meet the size bound, and no more points are put in it than
    // the size bound asks along its length (CGAL halves edges: at most
    // twice as many pieces). Refined for shape as well, its triangles
    // could not be well shaped above the floor, and it took 258 points
    // spaced by the floor.
    Scene scene;
    scene.materials.push_back(Material{"white", Color(0.5), Color(0.0)});
    scene.addPatch({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, 0);
    const double w = 0.002, len = 0.4;
    const int strip = scene.addPatch({{1.1, 0, 0}, {1.1 + w, 0, 0}, {1.1 + w, len, 0}, {1.1, len, 0}}, 0);
    DiscontinuitySet none;
    none.perPatch.resize(scene.patches.size());
    const DisplayMeshOptions o = refined();
    const double bound = o.refineSize * scene.diameter();
    ASSERT_LT(w, o.shapeFloor * bound);
    const DisplayMesh m = buildDisplayMesh(scene, none, o);
    const int nv = m.patchVertexBegin[strip + 1] - m.patchVertexBegin[strip];
    const int along = int(std::ceil(len / bound));
    std::printf("[ strip ] %d vertices (size bound %.3f: %d pieces along it)\n", nv, bound, along);
    EXPECT_LE(nv, 2 * (2 * along + 1));
    for (int t = m.patchTriangleBegin[strip]; t < m.patchTriangleBegin[strip + 1]; ++t)
        for (int e = 0; e < 3; ++e)
            EXPECT_LE(glm::length(m.vertices[m.triangles[t][e]] -
                                  m.vertices[m.triangles[t][(e + 1) % 3]]),
                      bound * (1 + 1e-9));
    // The square beside it is refined as before: to the size bound, with
    // well-shaped triangles (no angle below CGAL's bound of 20.7 degrees,
    // less a margin for the boundary).
    double smallest = 180.0;
    for (int t = m.patchTriangleBegin[0]; t < m.patchTriangleBegin[1]; ++t)
        for (int e = 0; e < 3; ++e) {
            const Vec3 a = m.vertices[m.triangles[t][e]], b = m.vertices[m.triangles[t][(e + 1) % 3]],
                       c = m.vertices[m.triangles[t][(e + 2) % 3]];
            const double cosine = glm::dot(glm::normalize(b - a), glm::normalize(c - a));
            smallest = std::min(smallest, std::acos(std::clamp(cosine, -1.0, 1.0)) * 180.0 / kPi);
        }
    EXPECT_GT(smallest, 20.0);
}
