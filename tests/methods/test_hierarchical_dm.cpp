// Hierarchical radiosity on a discontinuity mesh: the element trees' 2D BSP
// along segments, and the final gather against exact answers in a scene where
// the visible part of the light is known in closed form.
#include <hrad/core/builtin_scenes.h>
#include <hrad/core/error.h>
#include <hrad/core/form_factor.h>
#include <hrad/core/lagrange_field.h>
#include <hrad/core/obj_loader.h>
#include <hrad/core/polygon.h>
#include <hrad/core/segment_distance.h>
#include <hrad/core/solution.h>
#include <hrad/core/visibility.h>
#include <hrad/discontinuity/discontinuity.h>
#include <hrad/hierarchy/element_tree.h>
#include <hrad/hierarchy/hierarchical_method.h>
#include <hrad/hierarchy/hierarchical_solver.h>
#include <hrad/methods/hierarchical_dm.h>

#include "../hierarchy/room_with_box.h"
#include "visible_factor.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <map>
#include <set>
#include <string>

#include <cmath>

using namespace hrad;
using namespace hrad::hierarchy;
using namespace hrad::dm;
using namespace hrad::methods;

namespace {

void addQuad(Scene& s, Vec3 o, Vec3 u, Vec3 v, int material) {
    s.addPatch({o, o + u, o + u + v, o + v}, material);
}

Scene shadowScene() {
    return hrad::testing::shadowScene();
}

/// The form factor from floor point x to the part of the light (patch 1)
/// that the occluder (patch 2) does not hide.
double visibleFactor(const Scene& s, Vec3 x) {
    return hrad::testing::visibleFactor(s, 2, s.patches[1].vertices, x);
}

}  // namespace

TEST(ElementTreeBsp, NoLeafStraddlesASegment) {
    Scene s;
    s.materials.push_back(Material{"m", Color(0.5), Color(0.0)});
    addQuad(s, {0, 0, 0}, {0, 0, 1}, {1, 0, 0}, 0);
    ElementTree t(s);
    const Patch& p = s.patches[0];
    // Two crossing segments and one that ends inside the patch.
    const std::vector<std::array<Vec2, 2>> segs = {
        {p.frame.toLocal({0.1, 0, 0.2}), p.frame.toLocal({0.9, 0, 0.7})},
        {p.frame.toLocal({0.2, 0, 0.9}), p.frame.toLocal({0.8, 0, 0.1})},
        {p.frame.toLocal({0.5, 0, 0.5}), p.frame.toLocal({0.5, 0, 0.95})}};
    const int splits = t.splitAlongSegments(0, segs);
    EXPECT_GE(splits, 3);
    double area = 0.0;
    for (const int e : t.patchLeaves(0)) {
        area += t.area(e);
        const auto poly = t.polygon2d(e);
        for (const auto& sg : segs) {
            // No leaf has corners strictly on both sides of a segment whose
            // interior passes through it: test the segment's points inside.
            const Vec2 d = sg[1] - sg[0];
            const Vec2 nrm = glm::normalize(Vec2(-d.y, d.x));
            double lo = kInf, hi = -kInf;
            for (const Vec2& q : poly) {
                lo = std::min(lo, glm::dot(nrm, q - sg[0]));
                hi = std::max(hi, glm::dot(nrm, q - sg[0]));
            }
            if (!(lo < -1e-9 && hi > 1e-9)) continue;
            // The line crosses the leaf: the segment itself must not.
            for (int k = 1; k < 100; ++k) {
                const Vec2 q = sg[0] + (k / 100.0) * d;
                double inside = kInf;
                for (std::size_t i = 0; i < poly.size(); ++i) {
                    const Vec2 a = poly[i], b = poly[(i + 1) % poly.size()];
                    inside = std::min(inside, cross2(b - a, q - a) / glm::length(b - a));
                }
                EXPECT_LE(inside, 1e-9) << "leaf " << e << " straddles a segment";
            }
        }
    }
    EXPECT_NEAR(area, 1.0, 1e-12);
}

TEST(HierarchicalDM, FinalGatherMatchesTheExactVisibleLight) {
    const Scene s = shadowScene();
    const Visibility vis(s);
    HierarchicalDMOptions o;
    o.displayMesh.refineSize = 0.05;
    const HierarchicalDMResult r = solveHierarchicalDM(s, vis, o);
    const MeshSolution& d = r.display;
    ASSERT_EQ(d.vertexRadiosity.size(), d.vertices.size());
    // Parallel edges of light and occluder: the wedges are D1 (Heckbert 1992).
    EXPECT_GT(r.display.stats["discontinuity"]["segments_d1"].get<int>(), 0);
    // Each triangle carries the level and id of the leaf under its centroid.
    ASSERT_EQ(d.level.size(), d.size());
    EXPECT_GT(*std::max_element(d.level.begin(), d.level.end()), 0);
    std::set<double> leafSet;
    for (const DataArray& a : r.leaves.extraCellData)
        if (a.name == "element_id") leafSet.insert(a.values.begin(), a.values.end());
    ASSERT_FALSE(leafSet.empty());
    int withId = 0;
    for (const DataArray& a : d.extraCellData)
        if (a.name == "element_id") {
            ++withId;
            ASSERT_EQ(a.values.size(), d.size());
            for (double id : a.values) EXPECT_TRUE(leafSet.count(id)) << id;
        }
    EXPECT_EQ(withId, 1);
    const double rhoE = 0.5 * 1.0;  // rho * exitance (pi * 1/pi)
    double worstLit = 0.0, sumPen = 0.0, sumRef = 0.0;
    int penumbra = 0, lit = 0, umbra = 0;
    std::vector<int> onFloor(d.vertices.size(), 0);
    for (std::size_t e = 0; e < d.size(); ++e)
        if (d.patch[e] == 0)
            for (std::uint32_t c = d.cornerOffset[e]; c < d.cornerOffset[e + 1]; ++c)
                onFloor[d.corners[c]] = 1;
    for (std::size_t v = 0; v < d.vertices.size(); ++v) {
        const Vec3 x = d.vertices[v];
        // Vertices on the floor's boundary are gathered just inside it.
        if (!onFloor[v] || std::max(std::abs(x.x), std::abs(x.z)) > 2.0 - 1e-9) continue;
        const double exact = rhoE * visibleFactor(s, x);
        const double open = rhoE * pointPolygonFormFactor(x, {0, 1, 0}, s.patches[1].vertices);
        const double got = d.vertexRadiosity[v].x;
        EXPECT_GE(got, 0.0);
        if (exact >= open * (1 - 1e-12)) {
            ++lit;
            worstLit = std::max(worstLit, std::abs(got - exact) / exact);
        } else if (exact <= 1e-12) {
            ++umbra;
            EXPECT_NEAR(got, 0.0, 1e-12);
        } else {
            ++penumbra;
            sumPen += (got - exact) * (got - exact);
            sumRef += open * open;
        }
    }
    std::printf(
        "[ dm ] floor vertices: %d lit, %d penumbra, %d umbra; lit max rel %.2e, "
        "penumbra rms rel %.3f\n",
        lit, penumbra, umbra, worstLit, std::sqrt(sumPen / std::max(sumRef, 1e-300)));
    EXPECT_GT(lit, 10);
    EXPECT_GT(umbra, 3);
    EXPECT_GT(penumbra, 10);
    // Fully lit: Lambert's closed form, exact up to rounding.
    EXPECT_LT(worstLit, 1e-9);
    // Penumbra: 64 stratified rays; RMS error relative to the unoccluded
    // value of the kernel-weighted visible fraction, about 64^(-3/4) = 4%.
    EXPECT_LT(std::sqrt(sumPen / sumRef), 0.04);
}

TEST(HierarchicalDM, GatherAtSplitsDirectAndReflected) {
    // Furnace: E = 1 and rho = 0.5 everywhere, so B = 2, the irradiance is
    // H = (B - E) / rho = 2, of which the emitters' own E gives 1 and the
    // reflected radiosity B - E = 1 the other 1.
    const Scene s = furnaceScene(1.0, Color(0.5), Color(1.0 / kPi));
    const Visibility vis(s);
    HierarchicalSolver solver(s, vis, HierarchicalOptions{});
    solver.run();
    for (int p = 0; p < int(s.patches.size()); ++p)
        for (const Vec2 uv : {Vec2(0.5, 0.5), Vec2(0.1, 0.2), Vec2(0.9, 0.95)}) {
            const Patch& P = s.patches[p];
            const Vec3 x = P.vertices[0] + uv.x * (P.vertices[1] - P.vertices[0]) +
                           uv.y * (P.vertices[3] - P.vertices[0]);
            // Every link of x's path is fully visible and the links partition
            // the other faces, so the exact point factors sum to 1: what is
            // left is the sources' own error, held to 0.3% per leaf by the
            // furnace tests of the hierarchy.
            std::uint64_t rays = 0;
            EXPECT_NEAR(solver.gatherAt(p, x, false, 4, 1, rays).x, 2.0, 2 * 3e-3) << p;
            EXPECT_NEAR(solver.gatherAt(p, x, true, 4, 1, rays).x, 1.0, 2 * 3e-3) << p;
            EXPECT_EQ(rays, 0u);
        }
}

namespace {

struct FloorPoint {
    Vec3 x;
    Color reference;
};

/// tests/data/cornell_floor_reference.csv: a 24 x 24 grid of points on the
/// Cornell box floor with path-traced radiosity, regenerated by
///   hrad reference cornell --points FLOOR.csv --out cornell_floor_reference.csv
///       --min-paths 4096 --max-paths 131072 --target-error 0.004
/// where FLOOR.csv holds x = 20 + 510 (i + 0.5) / 24, z = 20 + 520 (j + 0.5) / 24,
/// y = 0, normal (0, 1, 0) for i, j = 0..23 (median standard error 0.35%).
std::vector<FloorPoint> floorReference() {
    std::FILE* f = std::fopen(HRAD_TEST_DATA "/cornell_floor_reference.csv", "r");
    EXPECT_NE(f, nullptr);
    std::vector<FloorPoint> out;
    if (!f) return out;
    char line[512];
    EXPECT_NE(std::fgets(line, sizeof line, f), nullptr);  // header
    double v[12];
    while (std::fgets(line, sizeof line, f))
        if (std::sscanf(line, "%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf,%lf", &v[0], &v[1],
                        &v[2], &v[3], &v[4], &v[5], &v[6], &v[7], &v[8], &v[9], &v[10],
                        &v[11]) == 12)
            out.push_back({{v[0], v[1], v[2]}, {v[6], v[7], v[8]}});
    std::fclose(f);
    return out;
}

}  // namespace

TEST(HierarchicalDM, CornellFloorBeatsRegularSubdivision) {
    // The same hierarchy at its defaults, with and without discontinuity
    // meshing (about the same number of leaves), judged by path-traced
    // radiosity on the floor: everywhere, and within 2% of the scene's
    // diameter of a D1/D2 shadow boundary (Lischinski et al. 1993, fig. 7).
    const Scene scene = builtinScene("cornell");
    const Visibility vis(scene);
    const std::vector<FloorPoint> pts = floorReference();
    ASSERT_EQ(pts.size(), 576u);
    int floor = -1;
    for (int p = 0; p < int(scene.patches.size()); ++p)
        if (scene.patches[p].normal().y > 0.99 && std::abs(scene.patches[p].centroid.y) < 1e-6)
            floor = p;
    ASSERT_GE(floor, 0);

    const MeshSolution regular = solveHierarchical(scene, vis, HierarchicalOptions{});
    const HierarchicalDMResult dm = solveHierarchicalDM(scene, vis, HierarchicalDMOptions{});
    const DiscontinuitySet set = computeDiscontinuities(scene);
    const double near = 0.02 * scene.diameter();
    auto nearShadow = [&](Vec3 x) {
        for (const auto& s : set.perPatch[floor]) {
            if (s.order == 0) continue;
            if (segmentDistance(x, s.a3, s.b3) <= near) return true;
        }
        return false;
    };
    auto errors = [&](const MeshSolution& m) {
        const SolutionField field(scene, m);
        double sqAll = 0, refAll = 0, sqNear = 0, refNear = 0;
        int nNear = 0;
        for (const FloorPoint& q : pts) {
            const double r = luminance(q.reference);
            const double d = luminance(field.smooth(floor, q.x)) - r;
            sqAll += d * d;
            refAll += r * r;
            if (nearShadow(q.x)) {
                sqNear += d * d;
                refNear += r * r;
                ++nNear;
            }
        }
        EXPECT_GT(nNear, 30);
        return std::pair{std::sqrt(sqAll / refAll), std::sqrt(sqNear / refNear)};
    };
    const auto [regAll, regNear] = errors(regular);
    const auto [dmAll, dmNear] = errors(dm.display);
    const double leavesRegular = double(regular.size()), leavesDM = double(dm.leaves.size());
    std::printf("[ cornell floor ] hierarchical: %zu leaves, L2 %.4f, near shadows %.4f\n",
                regular.size(), regAll, regNear);
    std::printf("[ cornell floor ] hierarchical-dm: %zu leaves, L2 %.4f, near shadows %.4f\n",
                dm.leaves.size(), dmAll, dmNear);
    EXPECT_NEAR(leavesDM / leavesRegular, 1.0, 0.1);
    EXPECT_LT(dmAll, regAll);
    EXPECT_LT(dmNear, regNear);
}

TEST(HierarchicalDM, EveryPhaseReportsProgressAndLeavesTheResultAlone) {
    // The phases that last on large scenes (a 200,000-quad grid spends about
    // a minute in them) report through the progress observer that `hrad
    // solve` shows with a rate and an ETA: each ends once, with all its work
    // counted. Observing changes nothing in the result.
    const Scene s = shadowScene();
    const Visibility vis(s);
    HierarchicalDMOptions o;
    o.displayMesh.refineSize = 0.1;
    const HierarchicalDMResult quiet = solveHierarchicalDM(s, vis, o);

    struct Seen {
        std::uint64_t total = 0, done = 0;
        int finished = 0;
    };
    std::map<std::string, Seen> seen;
    o.hierarchy.progress = [&](const Progress& p) {
        Seen& x = seen[std::string(p.phase)];
        EXPECT_EQ(x.finished, 0) << p.phase << " reported after its end";
        x.total = p.total;
        x.done = p.done;
        x.finished += p.finished;
    };
    const HierarchicalDMResult observed = solveHierarchicalDM(s, vis, o);
    const std::size_t n = s.patches.size();
    const std::map<std::string, std::uint64_t> want = {
        {"discontinuities (topology)", n},
        {"discontinuities (contacts)", n},
        {"display mesh (triangulation)", n},
        {"display mesh (conforming)", n},
        {"display mesh (extraction)", n},
        {"display mesh (contact split)", n},
        // 4 light vertices meet 12 edges (VE), 4 light edges 12 vertices (EV).
        {"discontinuities (wedges)", 4 * (12 + 12)},
        {"final gather (display vertices)", quiet.display.vertices.size()},
        // The triangles whose direct light is gathered at their centroid
        // (HierarchicalDMOptions::cellTolerance).
        {"final gather (display triangles)",
         quiet.display.stats["final_gather"]["cells_gathered"].get<std::uint64_t>()}};
    for (const auto& [phase, total] : want) {
        ASSERT_TRUE(seen.count(phase)) << phase;
        EXPECT_EQ(seen[phase].finished, 1) << phase;
        EXPECT_EQ(seen[phase].total, total) << phase;
        EXPECT_EQ(seen[phase].done, total) << phase;
    }
    EXPECT_EQ(observed.display.vertices, quiet.display.vertices);
    EXPECT_EQ(observed.display.corners, quiet.display.corners);
    EXPECT_EQ(observed.display.radiosity, quiet.display.radiosity);
    EXPECT_EQ(observed.leaves.radiosity, quiet.leaves.radiosity);
}

TEST(HierarchicalDM, EveryScaleTheLoaderAcceptsGivesTheSameSolution) {
    // The Cornell box from the smallest diameter to the largest coordinate
    // the loader accepts, and by 3.7 (not a power of two, so every
    // coordinate rounds differently). Rounding once decided the order of
    // congruent shadow segments, the start corner of a clipped element, the
    // integration side of congruent elements, whether a quadrature cell in
    // contact with the source's plane was smooth, and (Embree's floats) on
    // which side of a silhouette edge a grazing shadow ray fell: 7,630
    // elements and 154,102 links at scale 1, 7,626 elements at 1e15, 154,408
    // links at 1e-3.
    HierarchicalDMOptions opts;  // the hierarchy's defaults; a cheap display mesh
    opts.displayMesh.refineSize = 0.0;
    opts.gatherRays = 1;
    opts.indirectRays = 1;
    const Scene ref = builtinScene("cornell");
    const Visibility vref(ref);
    const HierarchicalDMResult a = solveHierarchicalDM(ref, vref, opts);
    const std::vector<Vec3> box = {ref.bounds().lo, ref.bounds().hi};
    double far = 0.0;
    for (const Vec3& v : box) far = std::max({far, std::abs(v.x), std::abs(v.y), std::abs(v.z)});
    const double smallest = 1.01 * kMinSceneDiameter / ref.diameter();
    const double largest = 0.99 * kMaxCoordinate / far;
    for (double scale : {smallest, 1e-3, 3.7, 1e15, largest}) {
        Scene s = builtinScene("cornell");
        scaleScene(s, scale);
        const Visibility vis(s);
        const HierarchicalDMResult b = solveHierarchicalDM(s, vis, opts);
        ASSERT_EQ(b.leaves.stats["elements"]["total"], a.leaves.stats["elements"]["total"])
            << "scale " << scale;
        EXPECT_EQ(b.leaves.stats["links"]["total"], a.leaves.stats["links"]["total"])
            << "scale " << scale;
        ASSERT_EQ(b.leaves.size(), a.leaves.size());
        // The same tree, links and shadow rays: what is left is double
        // rounding (1e-16 an operation) through the quadratures and the
        // iterative solve, and a float-stored form factor rounded the other
        // way (measured: 3e-12). One shadow ray that changed sides moves the
        // solution by about 1e-7.
        double d2 = 0.0, r2 = 0.0;
        for (std::size_t i = 0; i < a.leaves.size(); ++i)
            for (int c = 0; c < 3; ++c) {
                const double d = b.leaves.radiosity[i][c] - a.leaves.radiosity[i][c];
                d2 += a.leaves.area[i] * d * d;
                r2 += a.leaves.area[i] * a.leaves.radiosity[i][c] * a.leaves.radiosity[i][c];
            }
        EXPECT_LE(std::sqrt(d2 / r2), 1e-9) << "scale " << scale;
    }
}

TEST(HierarchicalDM, PassZeroStopsWhenTheSweepsDiverge) {
    // A closed cube of reflectance 0.95 with one wall twice gains 9% of its
    // light a bounce (tests/hierarchy/test_duplicate_faces.cpp): the sweeps
    // of pass 0 on the discontinuity mesh stop with the hierarchical
    // solve's error, and the cube without the copy solves.
    Scene doubled = furnaceScene(1.0, Color(0.95), Color(1.0 / kPi));
    const Scene single = doubled;
    doubled.patches.push_back(doubled.patches[2]);
    HierarchicalDMOptions o;
    o.hierarchy.maxPasses = 1;
    std::string message;
    try {
        const Visibility vis(doubled);
        solveHierarchicalDM(doubled, vis, o);
    } catch (const Error& e) {
        message = e.what();
    }
    EXPECT_NE(message.find("hierarchical solve diverges"), std::string::npos) << message;
    const Visibility vis(single);
    EXPECT_NO_THROW(solveHierarchicalDM(single, vis, o));
}

namespace {

/// Area-weighted mean red radiosity of the display mesh over `patches`.
double meanOver(const MeshSolution& d, const std::set<int>& patches) {
    double sum = 0.0, area = 0.0;
    for (std::size_t e = 0; e < d.size(); ++e)
        if (patches.count(d.patch[e])) {
            sum += d.area[e] * d.radiosity[e].x;
            area += d.area[e];
        }
    return sum / area;
}

}  // namespace

// The floor runs on under boxes open at the bottom. Its elements that hold
// part of a footprint must be sources of their exposed part's radiosity and
// hand what they gather to that part: else a link to one counts the hidden
// area twice (in its mean and in the shadow rays that end under the box),
// and the whole room is lit too little (room-boxes-50: -1.35% mean signed
// error at the box sides, -0.2% without the double count). The same room
// with the floor cut into the quads around the footprints has the same
// exposed surfaces and so the same answer; the ceiling, lit only by
// reflection, shows the loss most.
TEST(HierarchicalDM, AFloorUnderBoxesLightsTheRoomAsTheFloorCutAroundThem) {
    const Scene whole = hrad::test::closedRoomWithBoxGrid(4, 0.12, false),
                cut = hrad::test::closedRoomWithBoxGrid(4, 0.12, true);
    HierarchicalDMOptions o;
    o.hierarchy.threads = 2;
    // A loose epsilon keeps the links to the floor coarse, where they hold
    // hidden area, and the test quick.
    o.hierarchy.boundsEpsilon = 1e-3;
    const Visibility visWhole(whole), visCut(cut);
    const HierarchicalDMResult a = solveHierarchicalDM(whole, visWhole, o);
    const HierarchicalDMResult b = solveHierarchicalDM(cut, visCut, o);
    const double ceilingWhole = meanOver(a.display, {5, 6, 7, 8}),
                 ceilingCut = meanOver(b.display, {5, 6, 7, 8});
    const double wallsWhole = meanOver(a.display, {1, 2, 3, 4}),
                 wallsCut = meanOver(b.display, {1, 2, 3, 4});
    std::printf("[ dm ] ceiling %.5f whole floor, %.5f cut (%+.2f%%); walls %.5f, %.5f (%+.2f%%)\n",
                ceilingWhole, ceilingCut, 100.0 * (ceilingWhole / ceilingCut - 1.0), wallsWhole,
                wallsCut, 100.0 * (wallsWhole / wallsCut - 1.0));
    // Both are the method's answer for the same exposed surfaces, meshed
    // differently: they differ by the method's error at this epsilon, about
    // 1% (the ceiling, lit by reflection alone, more). Counting the hidden
    // area twice made the ceiling 5.3% and the walls 2.7% too dark here.
    EXPECT_NEAR(ceilingWhole / ceilingCut, 1.0, 0.015);
    EXPECT_NEAR(wallsWhole / wallsCut, 1.0, 0.01);
}

// A carpet lies 1 mm over the whole floor (office3's), and two boxes stand
// through it 3 mm apart. The floor is hidden but for the strip between the
// boxes, whose points see the boxes' sides under the carpet: the floor's
// elements hold 0.09% exposed area, and hand what they gather to it scaled
// by area / exposed area, 1100 at the root. Their links' visible fraction
// must come from their exposed part at its exact share of the area: taken
// from shadow rays over the whole floor, all blocked by the carpet, the
// difference estimate that remains (a few percent) came back 1100 times,
// the floor reflected over a hundred times what it received and the solve
// diverged.
// The floor's light is then nil, and the room is lit as without the floor.
TEST(HierarchicalDM, AFloorUnderACarpetSeenThroughASlitLightsNothing) {
    const Scene withFloor = hrad::test::closedRoomWithCarpet(true),
                without = hrad::test::closedRoomWithCarpet(false);
    HierarchicalDMOptions o;
    o.hierarchy.threads = 2;
    o.hierarchy.boundsEpsilon = 1e-3;
    const Visibility visWith(withFloor), visWithout(without);
    HierarchicalDMResult a, b;
    ASSERT_NO_THROW(a = solveHierarchicalDM(withFloor, visWith, o));
    b = solveHierarchicalDM(without, visWithout, o);
    // Patches 1-4 are the walls and 5-8 the ceiling with the floor, one
    // less without it; the carpet is last in both.
    const double ceilingWith = meanOver(a.display, {5, 6, 7, 8}),
                 ceilingWithout = meanOver(b.display, {4, 5, 6, 7});
    const double wallsWith = meanOver(a.display, {1, 2, 3, 4}),
                 wallsWithout = meanOver(b.display, {0, 1, 2, 3});
    const double carpetWith = meanOver(a.display, {int(withFloor.patches.size()) - 1}),
                 carpetWithout = meanOver(b.display, {int(without.patches.size()) - 1});
    std::printf("[ dm ] ceiling %.5f with floor, %.5f without (%+.2f%%); walls %.5f, %.5f "
                "(%+.2f%%); carpet %.5f, %.5f (%+.2f%%)\n",
                ceilingWith, ceilingWithout, 100.0 * (ceilingWith / ceilingWithout - 1.0),
                wallsWith, wallsWithout, 100.0 * (wallsWith / wallsWithout - 1.0), carpetWith,
                carpetWithout, 100.0 * (carpetWith / carpetWithout - 1.0));
    // The same exposed surfaces, meshed alike: they differ by the method's
    // sampling error at this epsilon (as the cut floor's test above).
    EXPECT_NEAR(ceilingWith / ceilingWithout, 1.0, 0.015);
    EXPECT_NEAR(wallsWith / wallsWithout, 1.0, 0.01);
    EXPECT_NEAR(carpetWith / carpetWithout, 1.0, 0.015);
}

TEST(HierarchicalDM, WithABasisItsLeavesAreLagrangeCellsOfItsDegree) {
    // mesh_ho.vtu of hierarchical-dm: every leaf (triangles, quads and the
    // convex polygons of its line splits, the latter as fans of triangles)
    // as Lagrange cells of the basis's degree with (k+1)(k+2)/2 or (k+1)^2
    // nodes. A linear field's mean over a polygon is its value at the
    // polygon's centroid, so for the linear basis the cells' field there is
    // the leaf's radiosity.
    const Scene scene = hrad::builtinScene("cornell");
    const Visibility vis(scene);
    for (const ElementBasis basis : {ElementBasis::Linear, ElementBasis::Cubic}) {
        SCOPED_TRACE(std::string(toString(basis)));
        HierarchicalDMOptions o;
        o.hierarchy.basis = basis;
        o.hierarchy.boundsEpsilon = 1e-3;
        // The leaves (mesh.vtp) then keep the solve's means, not the final
        // gather's values at their centroids.
        o.hierarchy.finalGather = false;
        const HierarchicalDMResult r = solveHierarchicalDM(scene, vis, o);
        const LagrangeMesh& m = r.highOrder;
        const int k = int(basis);
        ASSERT_EQ(m.degree, k);
        ASSERT_GE(m.cellCount(), r.leaves.size());
        for (std::size_t c = 0; c < m.cellCount(); ++c)
            ASSERT_EQ(m.offsets[c + 1] - m.offsets[c],
                      std::uint32_t(m.quad[c] ? (k + 1) * (k + 1) : (k + 1) * (k + 2) / 2))
                << "cell " << c;
        if (basis != ElementBasis::Linear) continue;
        const LagrangeField field(scene, m);
        double worst = 0.0;
        for (std::size_t e = 0; e < r.leaves.size(); ++e) {
            const int p = r.leaves.patch[e];
            const std::vector<Vec3> poly = r.leaves.polygon(e);
            const Vec2 uv = scene.patches[std::size_t(p)].frame.toLocal(polygonCentroid(poly));
            const std::optional<Color> b = field.radiosity(p, uv);
            ASSERT_TRUE(b.has_value()) << "leaf " << e;
            const Color mean = r.leaves.radiosity[e];
            for (int ch = 0; ch < 3; ++ch)
                worst = std::max(worst, std::abs((*b)[ch] - mean[ch]) / std::max(mean[ch], 1e-3));
        }
        EXPECT_LT(worst, 1e-6);
    }
}
