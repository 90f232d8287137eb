// Delaunay refinement of the display mesh ends on segments that nearly touch:
// the floor of the classic corridor scene (MGF) has 669 discontinuity
// segments, many near-parallel and a rounding error apart, and CGAL's
// refinement split them against each other down to that distance without
// end.
#include <hrad/discontinuity/dm_mesh.h>

#include "dm_checks.h"

#include <gtest/gtest.h>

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
