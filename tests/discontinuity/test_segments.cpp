// Discontinuity segments against configurations whose answer is known exactly.
#include <hrad/core/builtin_scenes.h>
#include <hrad/discontinuity/discontinuity.h>
#include <hrad/discontinuity/dm_mesh.h>

#include <gtest/gtest.h>

#include "dm_checks.h"

#include <cmath>
#include <map>

using namespace hrad;
using namespace hrad::dm;

namespace {

struct ShadowScene {
    Scene scene;
    int floor, emitter, occluder;
};

/// Floor [-5, 5]^2 at z = 0 facing up, a unit square emitter at z = 4 facing
/// down, and a square occluder (half-size 0.4, rotated) at z = 2.
ShadowScene shadowScene(double angle) {
    ShadowScene s;
    s.scene.materials.push_back(Material{"white", Color(0.5), Color(0.0)});
    s.scene.materials.push_back(Material{"light", Color(0.0), Color(1.0)});
    s.floor = s.scene.addPatch(square(0, 0, 0, 5, 0, true), 0);
    s.emitter = s.scene.addPatch(square(0, 0, 4, 0.5, 0, false), 1);
    s.occluder = s.scene.addPatch(square(0.2, 0.1, 2, 0.4, angle, false), 0);
    return s;
}

/// Central projection of x from v onto the plane z = 0 (similar triangles).
Vec3 project(Vec3 v, Vec3 x) {
    return v + (x - v) * (v.z / (v.z - x.z));
}

bool sameSegment(Vec3 a, Vec3 b, Vec3 c, Vec3 d, double tol) {
    return (glm::length(a - c) <= tol && glm::length(b - d) <= tol) ||
           (glm::length(a - d) <= tol && glm::length(b - c) <= tol);
}

void expectWedgeTraces(const ShadowScene& s, const DiscontinuitySet& set, int expectedOrder) {
    const double tol = 1e-9 * s.scene.diameter();
    const auto& L = s.scene.patches[s.emitter].vertices;
    const auto& O = s.scene.patches[s.occluder].vertices;
    // Umbra and penumbra boundaries: every occluder edge through every emitter
    // vertex (VE), every emitter edge through every occluder vertex (EV).
    std::vector<std::pair<Vec3, Vec3>> ve, ev;
    for (const Vec3& v : L)
        for (std::size_t k = 0; k < 4; ++k)
            ve.emplace_back(project(v, O[k]), project(v, O[(k + 1) % 4]));
    for (const Vec3& w : O)
        for (std::size_t k = 0; k < 4; ++k) {
            // The point of the emitter edge through w: reflect the edge at w.
            const Vec3 p = L[k], q = L[(k + 1) % 4];
            ev.emplace_back(w + (w - p) * (w.z / (p.z - w.z)), w + (w - q) * (w.z / (q.z - w.z)));
        }
    std::vector<int> veFound(ve.size(), 0);
    int evCount = 0;
    for (const auto& seg : set.perPatch[s.floor]) {
        if (seg.order == 0) continue;
        EXPECT_EQ(seg.order, expectedOrder);
        EXPECT_EQ(seg.emitter, s.emitter);
        EXPECT_EQ(seg.occluder, s.occluder);
        EXPECT_NEAR(seg.a3.z, 0.0, tol);
        EXPECT_NEAR(seg.b3.z, 0.0, tol);
        const auto& list = seg.kind == DiscontinuitySegment::VE ? ve : ev;
        bool match = false;
        for (std::size_t i = 0; i < list.size(); ++i)
            if (sameSegment(seg.a3, seg.b3, list[i].first, list[i].second, tol)) {
                match = true;
                if (seg.kind == DiscontinuitySegment::VE) ++veFound[i];
            }
        evCount += seg.kind == DiscontinuitySegment::EV;
        EXPECT_TRUE(match) << "segment (" << seg.a3.x << ", " << seg.a3.y << ") - (" << seg.b3.x
                           << ", " << seg.b3.y << ") kind " << int(seg.kind);
    }
    for (std::size_t i = 0; i < ve.size(); ++i) EXPECT_GE(veFound[i], 1) << "VE trace " << i;
    EXPECT_GT(evCount, 0);
    // Nothing is cast onto the emitter or the occluder in this scene.
    EXPECT_TRUE(set.perPatch[s.emitter].empty());
    EXPECT_TRUE(set.perPatch[s.occluder].empty());
}

}  // namespace

TEST(Discontinuity, GenericOccluderGivesD2ProjectionsOfItsEdges) {
    const ShadowScene s = shadowScene(0.5);
    const DiscontinuitySet set = computeDiscontinuities(s.scene);
    expectWedgeTraces(s, set, 2);
    EXPECT_EQ(set.stats.segmentsByOrder[0], 0);
    EXPECT_GT(set.stats.wedgesBuilt, 0);
}

TEST(Discontinuity, ParallelEdgesGiveD1) {
    // Occluder edges parallel to the emitter's: every critical plane holds an
    // emitter edge and an occluder edge (coincident VE and EV wedges).
    const ShadowScene s = shadowScene(0.0);
    const DiscontinuitySet set = computeDiscontinuities(s.scene);
    expectWedgeTraces(s, set, 1);
}

TEST(Discontinuity, BoxOnFloorGivesFootprintAsD0) {
    Scene scene;
    scene.materials.push_back(Material{"white", Color(0.5), Color(0.0)});
    const int floor = scene.addPatch(square(0, 0, 0, 5, 0, true), 0);
    // An axis-aligned box [0,1] x [0,2] x [0,1.5], with its bottom face.
    const Vec3 c[8] = {{0, 0, 0},   {1, 0, 0},   {1, 2, 0},   {0, 2, 0},
                       {0, 0, 1.5}, {1, 0, 1.5}, {1, 2, 1.5}, {0, 2, 1.5}};
    const int faces[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4},
                             {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
    for (const auto& f : faces) scene.addPatch({c[f[0]], c[f[1]], c[f[2]], c[f[3]]}, 0);
    const DiscontinuitySet set = computeContacts(scene);
    const double tol = 1e-9 * scene.diameter();
    const auto& segs = set.perPatch[floor];
    ASSERT_EQ(segs.size(), 4u);
    for (int k = 0; k < 4; ++k) {
        bool found = false;
        for (const auto& s : segs) {
            EXPECT_EQ(s.order, 0);
            EXPECT_EQ(s.kind, DiscontinuitySegment::Contact);
            found |= sameSegment(s.a3, s.b3, c[k], c[(k + 1) % 4], tol);
        }
        EXPECT_TRUE(found) << "footprint edge " << k;
    }
    // The box's side faces meet the floor at their own boundary: nothing there.
    for (std::size_t p = 1; p < scene.patches.size(); ++p) EXPECT_TRUE(set.perPatch[p].empty());
}

TEST(Discontinuity, InterpenetratingQuadsGiveIntersectionOnBoth) {
    Scene scene;
    scene.materials.push_back(Material{"white", Color(0.5), Color(0.0)});
    const int a = scene.addPatch(square(0, 0, 0, 1, 0, true), 0);
    const int b =
        scene.addPatch({{0.3, -0.5, -1}, {0.3, 0.5, -1}, {0.3, 0.5, 1}, {0.3, -0.5, 1}}, 0);
    const DiscontinuitySet set = computeContacts(scene);
    const double tol = 1e-9 * scene.diameter();
    for (int p : {a, b}) {
        ASSERT_EQ(set.perPatch[p].size(), 1u) << "patch " << p;
        const auto& s = set.perPatch[p][0];
        EXPECT_EQ(s.kind, DiscontinuitySegment::Intersection);
        EXPECT_EQ(s.featureB, p == a ? b : a);
        EXPECT_TRUE(sameSegment(s.a3, s.b3, {0.3, -0.5, 0}, {0.3, 0.5, 0}, tol))
            << p << ": " << s.a3.x << " " << s.a3.y << " " << s.a3.z << " / " << s.b3.x << " "
            << s.b3.y << " " << s.b3.z;
        // The 2D end points agree with the 3D ones.
        const Frame& f = scene.patches[p].frame;
        EXPECT_LE(glm::length(f.toWorld(s.a) - s.a3), tol);
        EXPECT_LE(glm::length(f.toWorld(s.b) - s.b3), tol);
    }
}

TEST(Discontinuity, OccluderTouchingEmitterPlaneDoesNotCrash) {
    ShadowScene s = shadowScene(0.3);
    // A vertical quad hanging from the emitter plane next to the emitter.
    s.scene.addPatch({{0.6, -0.5, 4}, {0.6, 0.5, 4}, {0.6, 0.5, 2.5}, {0.6, -0.5, 2.5}}, 0);
    // A vertical quad whose top edge lies on the emitter (a contact on it).
    s.scene.addPatch({{-0.2, 0.2, 3.5}, {0.3, 0.2, 3.5}, {0.3, 0.2, 4}, {-0.2, 0.2, 4}}, 0);
    // A quad whose edge lies on the emitter's edge line.
    s.scene.addPatch({{-0.5, -0.5, 4}, {0.5, -0.5, 4}, {0.5, -0.8, 3}, {-0.5, -0.8, 3}}, 0);
    const DiscontinuitySet set = computeDiscontinuities(s.scene);
    for (const auto& segs : set.perPatch)
        for (const auto& seg : segs) {
            EXPECT_TRUE(isFinite(seg.a3) && isFinite(seg.b3));
            EXPECT_GT(seg.length(), 0.0);
        }
    ASSERT_EQ(set.perPatch[s.emitter].size(), 1u);  // the contact of the quad standing on it
    EXPECT_EQ(set.perPatch[s.emitter][0].order, 0);
}

TEST(Discontinuity, SupportingLinesAreOrderedAndUnique) {
    const ShadowScene s = shadowScene(0.0);
    const DiscontinuitySet set = computeDiscontinuities(s.scene);
    const auto lines = supportingLines(s.scene, set, s.floor);
    ASSERT_FALSE(lines.empty());
    EXPECT_LT(lines.size(), set.perPatch[s.floor].size());  // coincident traces merged
    for (std::size_t i = 0; i + 1 < lines.size(); ++i)
        EXPECT_GE(lines[i].significance, lines[i + 1].significance);
    for (const auto& l : lines) {
        const auto& seg = set.perPatch[s.floor][l.segment];
        EXPECT_NEAR(l.side(seg.a), 0.0, 1e-9);
        EXPECT_NEAR(l.side(seg.b), 0.0, 1e-9);
    }
}

TEST(Discontinuity, CornellBoxRuns) {
    const Scene scene = builtinScene("cornell");
    const DiscontinuitySet set = computeDiscontinuities(scene);
    const auto& st = set.stats;
    std::printf(
        "cornell: emitters %lld, wedges %lld (VE %lld, EV %lld), culled %lld, degenerate "
        "%lld, empty %lld, candidates %lld (culled %lld), segments D0 %lld D1 %lld D2 %lld, "
        "skipped %lld, coplanar %lld, %.3f ms\n",
        (long long)st.emitters, (long long)st.wedgesBuilt, (long long)st.wedgesVE,
        (long long)st.wedgesEV, (long long)st.wedgesCulled, (long long)st.wedgesDegenerate,
        (long long)st.wedgesEmpty, (long long)st.candidatesTested, (long long)st.candidatesCulled,
        (long long)st.segmentsByOrder[0], (long long)st.segmentsByOrder[1],
        (long long)st.segmentsByOrder[2], (long long)st.segmentsSkipped,
        (long long)st.coplanarSkipped, 1e3 * st.seconds);
    EXPECT_EQ(st.emitters, 1);
    EXPECT_GE(st.segmentsByOrder[0], 8);  // two block footprints on the floor
    EXPECT_GT(st.segmentsByOrder[2], 0);
    for (const auto& segs : set.perPatch)
        for (const auto& seg : segs) EXPECT_TRUE(isFinite(seg.a3) && isFinite(seg.b3));
}

TEST(Discontinuity, ClosedCubeCastsWedgesOnlyFromSilhouetteEdges) {
    ShadowScene s = shadowScene(0.5);
    // Replace the thin occluder by a closed cube [-0.3, 0.3]^2 x [1.5, 2.1], faces outward.
    s.scene.patches.pop_back();
    const Vec3 c[8] = {{-0.3, -0.3, 1.5}, {0.3, -0.3, 1.5}, {0.3, 0.3, 1.5}, {-0.3, 0.3, 1.5},
                       {-0.3, -0.3, 2.1}, {0.3, -0.3, 2.1}, {0.3, 0.3, 2.1}, {-0.3, 0.3, 2.1}};
    const int faces[6][4] = {{0, 3, 2, 1}, {4, 5, 6, 7}, {0, 1, 5, 4},
                             {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}};
    for (const auto& f : faces) s.scene.addPatch({c[f[0]], c[f[1]], c[f[2]], c[f[3]]}, 0);
    const DiscontinuitySet set = computeDiscontinuities(s.scene);
    const double tol = 1e-9 * s.scene.diameter();
    const auto& L = s.scene.patches[s.emitter].vertices;
    // From each emitter vertex, the silhouette of a cube below it has at most 6
    // edges; edges between two faces both facing the vertex cast nothing.
    for (const Vec3& v : L) {
        int count = 0;
        for (const auto& seg : set.perPatch[s.floor]) {
            if (seg.kind != DiscontinuitySegment::VE) continue;
            for (int e = 0; e < 12; ++e) {
                static const int edges[12][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}, {4, 5}, {5, 6},
                                                 {6, 7}, {7, 4}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};
                const Vec3 a = c[edges[e][0]], b = c[edges[e][1]];
                // A VE trace of a vertical edge starts at its foot's projection.
                if (sameSegment(seg.a3, seg.b3, project(v, a), project(v, b), tol)) ++count;
            }
        }
        EXPECT_GE(count, 4);
        EXPECT_LE(count, 6);
    }
}

TEST(Discontinuity, EndsOnTheSameFeatureLineShareAKey) {
    // The end of a VE trace where the line from emitter vertex v through
    // occluder vertex w meets the floor is also the end of the EV traces of
    // the emitter edges at v through w: the same key, the same point (the
    // central projection of w from v), so the mesher welds them by feature.
    const ShadowScene s = shadowScene(0.5);
    const DiscontinuitySet set = computeDiscontinuities(s.scene);
    const double tol = 1e-9 * s.scene.diameter();
    std::map<std::int64_t, std::vector<Vec3>> ends;
    for (const auto& g : set.perPatch[s.floor]) {
        if (g.keyA >= 0) ends[g.keyA].push_back(g.a3);
        if (g.keyB >= 0) ends[g.keyB].push_back(g.b3);
    }
    int shared = 0;
    for (const auto& [key, pts] : ends) {
        shared += pts.size() >= 2;
        for (const Vec3& x : pts) EXPECT_LE(glm::length(x - pts.front()), tol) << key;
        // Each is the projection of an occluder vertex from an emitter vertex.
        bool projection = false;
        for (const Vec3& v : s.scene.patches[s.emitter].vertices)
            for (const Vec3& w : s.scene.patches[s.occluder].vertices)
                projection = projection || glm::length(project(v, w) - pts.front()) <= tol;
        EXPECT_TRUE(projection) << key;
    }
    EXPECT_GE(shared, 8);
    // The display mesh uses them.
    EXPECT_GT(buildDisplayMesh(s.scene, set).stats.featureWelds, 0);
}
