// Uniform meshing: exact tiling of patches, O(1) location, welded vertices
// and crack-free vertex reconstruction.
#include <hrad/core/builtin_scenes.h>
#include <hrad/core/error.h>
#include <hrad/core/form_factor.h>
#include <hrad/core/polygon.h>
#include <hrad/core/sampling.h>
#include <hrad/core/uniform_mesh.h>

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <set>
#include <vector>

namespace hrad {
namespace {

using Poly = std::vector<Vec3>;

/// A quad that is not a parallelogram, a triangle, a pentagon and a hexagon,
/// in planes that are not axis-aligned.
Scene mixedScene() {
    Scene s;
    s.materials.push_back(Material{"white", Color(0.5), Color(0.0)});
    s.addPatch({{0, 0, 0}, {4, 0, 0.5}, {3.5, 2, 1}, {0.5, 3, 0.5}}, 0);
    s.addPatch({{0, 0, 2}, {2, 1, 2.5}, {0.5, 2, 3}}, 0);
    Poly pent, hex;
    for (int i = 0; i < 5; ++i) {
        const double t = 2 * kPi * i / 5;
        pent.push_back({5 + std::cos(t), 1 + std::sin(t), 0.3 * std::cos(t)});
    }
    for (int i = 0; i < 6; ++i) {
        const double t = -2 * kPi * i / 6;
        hex.push_back({-3 + 1.5 * std::cos(t), 0.4 * std::sin(t), 1.5 * std::sin(t)});
    }
    s.addPatch(pent, 0);
    s.addPatch(hex, 0);
    return s;
}

std::vector<UniformMeshOptions> optionSets() {
    UniformMeshOptions a, b, c, d;
    a.elementsPerPatch = 1;
    b.elementsPerPatch = 16;
    c.elementsPerPatch = 50;
    d.maxEdgeRelative = 0.04;
    return {a, b, c, d};
}

void expectTiling(const Scene& scene, const UniformMesh& m) {
    ASSERT_EQ(m.patchFirst.size(), scene.patches.size() + 1);
    ASSERT_EQ(m.layout.size(), scene.patches.size());
    ASSERT_EQ(m.cornerOffset.size(), m.size() + 1);
    ASSERT_EQ(m.area.size(), m.size());
    for (std::size_t p = 0; p < scene.patches.size(); ++p) {
        double sum = 0.0;
        for (std::uint32_t e = m.patchFirst[p]; e < m.patchFirst[p + 1]; ++e) {
            ASSERT_EQ(m.patch[e], int(p));
            ASSERT_GT(m.area[e], 0.0);
            // Counter-clockwise about the patch normal.
            const std::vector<Vec3> poly = m.polygon(e);
            ASSERT_GT(glm::dot(newellNormal(poly), scene.patches[p].normal()), 0.0);
            sum += m.area[e];
        }
        EXPECT_NEAR(sum, scene.patches[p].area, 1e-12 * scene.patches[p].area) << "patch " << p;
    }
}

TEST(UniformMesh, ElementAreasSumToPatchAreas) {
    const Scene cornell = builtinScene("cornell"), mixed = mixedScene();
    for (const UniformMeshOptions& o : optionSets()) {
        expectTiling(cornell, buildUniformMesh(cornell, o));
        expectTiling(mixed, buildUniformMesh(mixed, o));
    }
    expectTiling(cornell, patchMesh(cornell));
    expectTiling(mixed, patchMesh(mixed));
}

TEST(UniformMesh, ElementCountsFollowTheOptions) {
    const Scene mixed = mixedScene();
    UniformMeshOptions o;
    o.elementsPerPatch = 16;
    const UniformMesh m = buildUniformMesh(mixed, o);
    EXPECT_EQ(m.patchFirst[1] - m.patchFirst[0], 16u);  // quad: 4 x 4
    EXPECT_EQ(m.patchFirst[2] - m.patchFirst[1], 16u);  // triangle: 4^2
    EXPECT_EQ(m.patchFirst[3] - m.patchFirst[2], 48u);  // pentagon: 3 fan triangles x 4^2
    EXPECT_EQ(m.layout[0].kind, 0);
    EXPECT_EQ(m.layout[1].kind, 1);
    EXPECT_EQ(m.layout[2].triangles, 3);

    // With a largest edge, no element edge exceeds it.
    const Scene cornell = builtinScene("cornell");
    UniformMeshOptions e;
    e.maxEdge = 40.0;
    const UniformMesh c = buildUniformMesh(cornell, e);
    double longest = 0.0;
    for (std::size_t i = 0; i < c.size(); ++i) {
        const std::vector<Vec3> poly = c.polygon(i);
        for (std::size_t k = 0; k < poly.size(); ++k)
            longest = std::max(longest, glm::length(poly[k] - poly[(k + 1) % poly.size()]));
    }
    EXPECT_LE(longest, 40.0 * (1 + 1e-9));
    EXPECT_GT(longest, 20.0);  // and it is not over-refined by a whole level
}

TEST(UniformMesh, LocateReturnsTheContainingElement) {
    const Scene cornell = builtinScene("cornell"), mixed = mixedScene();
    for (const Scene* s : {&cornell, &mixed}) {
        for (const UniformMeshOptions& o : optionSets()) {
            const UniformMesh m = buildUniformMesh(*s, o);
            Rng rng(17);
            for (std::size_t p = 0; p < s->patches.size(); ++p) {
                const Patch& patch = s->patches[p];
                const PolygonSampler sampler(patch.vertices);
                const double eps = 1e-9 * std::sqrt(patch.area);
                for (int k = 0; k < 200; ++k) {
                    const Vec3 x = sampler.sample(rng.uniform(), rng.uniform());
                    const int e = m.locate(*s, int(p), x);
                    ASSERT_GE(e, int(m.patchFirst[p]));
                    ASSERT_LT(e, int(m.patchFirst[p + 1]));
                    std::vector<Vec2> local;
                    for (const Vec3& v : m.polygon(e)) local.push_back(patch.frame.toLocal(v));
                    ASSERT_TRUE(pointInConvex2d(local, patch.frame.toLocal(x), eps))
                        << "patch " << p << " element " << e;
                }
                // Corners belong to an element touching them.
                for (const Vec3& v : patch.vertices) {
                    const int e = m.locate(*s, int(p), v);
                    std::vector<Vec2> local;
                    for (const Vec3& c : m.polygon(e)) local.push_back(patch.frame.toLocal(c));
                    EXPECT_TRUE(pointInConvex2d(local, patch.frame.toLocal(v), eps));
                }
            }
        }
    }
}

TEST(UniformMesh, VerticesAreWeldedWithinSmoothingGroups) {
    const Scene cornell = builtinScene("cornell");
    UniformMeshOptions o;
    o.elementsPerPatch = 16;
    const UniformMesh m = buildUniformMesh(cornell, o);
    std::vector<std::set<int>> patchesAt(m.vertices.size());
    for (std::size_t e = 0; e < m.size(); ++e)
        for (std::uint32_t c = m.cornerOffset[e]; c < m.cornerOffset[e + 1]; ++c)
            patchesAt[m.corners[c]].insert(m.patch[e]);
    auto group = [&](int p) { return cornell.groups[cornell.patches[p].group]; };
    // A vertex is shared only by coplanar patches of one material: the four
    // ceiling quads around the light, the left wall's two triangles.
    for (const auto& ps : patchesAt) {
        if (ps.size() < 2) continue;
        const int first = *ps.begin();
        for (int p : ps) {
            EXPECT_EQ(cornell.patches[p].material, cornell.patches[first].material);
            EXPECT_GT(glm::dot(cornell.patches[p].normal(), cornell.patches[first].normal()),
                      1 - 1e-9);
            EXPECT_EQ(group(p), group(first));
        }
    }
    // The room corner (0, 0, 559.2) is a corner of floor, back and right wall:
    // three vertices, one per plane, so the crease stays sharp.
    int corners = 0;
    for (std::size_t i = 0; i < m.vertices.size(); ++i)
        if (glm::length(m.vertices[i] - Vec3(0, 0, 559.2)) < 1e-6) ++corners;
    EXPECT_EQ(corners, 3);
    // Ceiling quads share the vertices along their common edges.
    int ceilingShared = 0;
    for (const auto& ps : patchesAt)
        if (ps.size() >= 2 && group(*ps.begin()) == "ceiling") ++ceilingShared;
    EXPECT_GT(ceilingShared, 0);
    // The light's corners are not welded to the ceiling: the emitter's edge
    // is a discontinuity of radiosity, not something to smooth over.
    int light = -1;
    for (std::size_t p = 0; p < cornell.patches.size(); ++p)
        if (cornell.material(cornell.patches[p]).isEmitter()) light = int(p);
    ASSERT_GE(light, 0);
    for (std::size_t i = 0; i < m.vertices.size(); ++i) {
        if (patchesAt[i].count(light)) {
            EXPECT_EQ(patchesAt[i].size(), 1u);
        }
    }
}

TEST(UniformMesh, VertexValuesOfAConstantFieldAreConstant) {
    const Scene cornell = builtinScene("cornell");
    for (const UniformMeshOptions& o : optionSets()) {
        const UniformMesh m = buildUniformMesh(cornell, o);
        const std::vector<Color> values(m.size(), Color(0.25, 0.5, 0.75));
        const std::vector<Color> v = m.vertexValues(values);
        ASSERT_EQ(v.size(), m.vertices.size());
        for (const Color& c : v) {
            EXPECT_NEAR(c.x, 0.25, 1e-14);
            EXPECT_NEAR(c.y, 0.5, 1e-14);
            EXPECT_NEAR(c.z, 0.75, 1e-14);
        }
    }
    // A linear field stays linear at the interior vertices of a regular grid.
    const Scene cube = furnaceScene();
    UniformMeshOptions o;
    o.elementsPerPatch = 64;
    const UniformMesh m = buildUniformMesh(cube, o);
    std::vector<Color> lin(m.size());
    for (std::size_t e = 0; e < m.size(); ++e)
        lin[e] = Color(m.centroid[e].x + 2 * m.centroid[e].y);
    const std::vector<Color> v = m.vertexValues(lin);
    for (std::size_t i = 0; i < m.vertices.size(); ++i) {
        const Vec3 x = m.vertices[i];
        const bool interior =
            std::abs(x.z) < 1e-12 && x.x > 1e-9 && x.x < 1 - 1e-9 && x.y > 1e-9 && x.y < 1 - 1e-9;
        if (interior) {
            EXPECT_NEAR(v[i].x, x.x + 2 * x.y, 1e-12);
        }
    }
}

TEST(UniformMesh, NonManifoldEdgeKeepsWeldedCorners) {
    // Two floor halves and a fin standing on their common edge. The halves
    // are one smoothing group and share their edge's vertices; the fin and
    // each side of a back-to-back panel keep their own.
    Scene s;
    s.materials.push_back(Material{"white", Color(0.5), Color(0.0)});
    s.addPatch({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, 0);
    s.addPatch({{1, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}}, 0);
    s.addPatch({{1, 0, 0}, {1, 1, 0}, {1, 1, 1}, {1, 0, 1}}, 0);
    // And a two-sided panel: the same square twice, back to back.
    s.addPatch({{0, 0, 2}, {1, 0, 2}, {1, 1, 2}, {0, 1, 2}}, 0);
    s.addPatch({{0, 0, 2}, {0, 1, 2}, {1, 1, 2}, {1, 0, 2}}, 0);
    UniformMeshOptions o;
    o.elementsPerPatch = 4;
    const UniformMesh m = buildUniformMesh(s, o);
    expectTiling(s, m);
    std::vector<std::set<int>> patchesAt(m.vertices.size());
    for (std::size_t e = 0; e < m.size(); ++e)
        for (std::uint32_t c = m.cornerOffset[e]; c < m.cornerOffset[e + 1]; ++c)
            patchesAt[m.corners[c]].insert(m.patch[e]);
    int onEdge = 0, onPanel = 0;
    for (std::size_t i = 0; i < m.vertices.size(); ++i) {
        const Vec3 x = m.vertices[i];
        if (x.x == 1.0 && x.z == 0.0) {
            EXPECT_TRUE(patchesAt[i] == (std::set<int>{0, 1}) || patchesAt[i] == std::set<int>{2});
            ++onEdge;
        }
        if (x.z == 2.0) {
            EXPECT_EQ(patchesAt[i].size(), 1u);
            ++onPanel;
        }
    }
    EXPECT_EQ(onEdge, 6);
    EXPECT_EQ(onPanel, 18);
    // A field that is 1 on patch 0 and 0 elsewhere: the floor's vertices on
    // the shared edge blend the two halves.
    std::vector<Color> f(m.size(), Color(0.0));
    for (std::uint32_t e = m.patchFirst[0]; e < m.patchFirst[1]; ++e) f[e] = Color(1.0);
    const std::vector<Color> v = m.vertexValues(f);
    for (std::size_t i = 0; i < m.vertices.size(); ++i) {
        const Vec3 x = m.vertices[i];
        if (x.x == 1.0 && x.z == 0.0) {
            // Equal areas from the two halves on the floor; the fin is alone.
            const bool fin = patchesAt[i] == std::set<int>{2};
            EXPECT_NEAR(v[i].x, fin ? 0.0 : 0.5, 1e-12);
        }
    }
}

TEST(UniformMesh, PatchMeshHasOneElementPerPatch) {
    const Scene cornell = builtinScene("cornell");
    const UniformMesh m = patchMesh(cornell);
    ASSERT_EQ(m.size(), cornell.patches.size());
    for (std::size_t p = 0; p < cornell.patches.size(); ++p) {
        EXPECT_EQ(m.cornerCount(p), int(cornell.patches[p].vertices.size()));
        EXPECT_EQ(m.locate(cornell, int(p), cornell.patches[p].centroid), int(p));
    }
}

TEST(UniformMesh, FurnaceElementRowsSumToOne) {
    // Every element of a closed cube sends all its energy to the others
    // (Cohen and Wallace 1993, eq. 4.19); shared-edge neighbours exercise
    // the adaptive near-singular quadrature.
    const Scene cube = furnaceScene();
    UniformMeshOptions o;
    o.elementsPerPatch = 9;
    const UniformMesh m = buildUniformMesh(cube, o);
    ASSERT_EQ(m.size(), 54u);
    std::vector<std::vector<Vec3>> polys;
    for (std::size_t e = 0; e < m.size(); ++e) polys.push_back(m.polygon(e));
    for (std::size_t i = 0; i < m.size(); ++i) {
        const Vec3 n = cube.patches[m.patch[i]].normal();
        double sum = 0.0;
        for (std::size_t j = 0; j < m.size(); ++j)
            if (m.patch[j] != m.patch[i]) sum += polygonFormFactor(polys[i], n, polys[j]);
        EXPECT_NEAR(sum, 1.0, 1e-5) << "element " << i;
    }
}

TEST(UniformMesh, ImpossibleBudgetsAreRefusedWithTheCountNeeded) {
    const Scene scene = builtinScene("cornell");
    UniformMeshOptions o;
    o.maxEdge = 1e-4;  // the Cornell box is in mm: about 1.6e14 elements
    try {
        buildUniformMesh(scene, o);
        FAIL() << "accepted";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("max edge 0.0001 would need"), std::string::npos)
            << e.what();
    }
    o = {};
    o.elementsPerPatch = std::numeric_limits<int>::max();
    EXPECT_THROW(buildUniformMesh(scene, o), Error);
    // Triangles too, where 4^levels once overflowed an int.
    Scene tri;
    tri.materials.push_back(Material{"m", Color(0.5), Color(1.0)});
    tri.addPatch({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, 0);
    o = {};
    o.maxEdge = 1e-9;
    EXPECT_THROW(buildUniformMesh(tri, o), Error);
    o.maxEdge = 0.01;
    // The longest edge, sqrt(2), in 256 pieces: 4^8 triangles.
    EXPECT_EQ(buildUniformMesh(tri, o).size(), std::size_t(1) << 16);
}

}  // namespace
}  // namespace hrad
