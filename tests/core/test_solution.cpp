// SolutionField: locating elements, flat values, mean value interpolation.
#include <hrad/core/sampling.h>
#include <hrad/core/solution.h>

#include <gtest/gtest.h>

#include <array>
#include <cmath>

namespace hrad {
namespace {

// A linear function of the position, per channel different.
Color linearField(Vec3 p) {
    return Color(1.0 + 2.0 * p.x + 3.0 * p.y, 0.5 - p.x + 0.25 * p.y, 4.0 + 0.1 * p.x - 2.0 * p.y);
}

// One rectangular patch [0,2] x [0,1] at z = 0, meshed as a quad on the left
// half and two triangles on the right half; a second patch with no elements.
struct Fixture {
    Scene scene;
    MeshSolution sol;
    Fixture() {
        scene.materials.push_back(Material{"white", Color(0.5), Color(0.0), false});
        scene.addPatch({{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {0, 1, 0}}, 0);
        scene.addPatch({{0, 0, 1}, {0, 1, 1}, {1, 1, 1}}, 0);
        sol.method = "test";
        sol.vertices = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 1, 0}, {1, 1, 0}, {2, 1, 0}};
        const std::array<std::uint32_t, 4> q{0, 1, 4, 3};
        const std::array<std::uint32_t, 3> t1{1, 2, 5}, t2{1, 5, 4};
        sol.addElement(q, 0, 1, Color(1.0));
        sol.addElement(t1, 0, 2, Color(2.0));
        sol.addElement(t2, 0, 2, Color(3.0));
        for (const Vec3& v : sol.vertices) sol.vertexRadiosity.push_back(linearField(v));
    }
};

TEST(MeshSolution, AddElementComputesArea) {
    Fixture f;
    ASSERT_EQ(f.sol.size(), 3u);
    EXPECT_NEAR(f.sol.area[0], 1.0, 1e-12);
    EXPECT_NEAR(f.sol.area[1], 0.5, 1e-12);
    EXPECT_NEAR(f.sol.area[2], 0.5, 1e-12);
    EXPECT_EQ(f.sol.polygon(1).size(), 3u);
}

TEST(MeshSolution, WeldMergesCoincidentVertices) {
    MeshSolution s;
    s.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 0, 1e-12}, {1, 1, 0}, {0, 1, 1e-12}};
    const std::array<std::uint32_t, 3> a{0, 1, 2}, b{3, 4, 5};
    s.addElement(a, 0, 0, Color(1.0));
    s.addElement(b, 0, 0, Color(3.0));
    s.weldVertices(1e-9);
    EXPECT_EQ(s.vertices.size(), 4u);
    s.reconstructVertexRadiosity();
    ASSERT_EQ(s.vertexRadiosity.size(), 4u);
    // The two shared vertices average both elements (equal areas).
    EXPECT_NEAR(s.vertexRadiosity[s.corners[1]].x, 2.0, 1e-12);
    EXPECT_NEAR(s.vertexRadiosity[s.corners[0]].x, 1.0, 1e-12);
}

TEST(SolutionField, LocateFindsContainingElement) {
    Fixture f;
    SolutionField field(f.scene, f.sol);
    EXPECT_EQ(field.locate(0, {0.5, 0.5, 0}), 0);
    EXPECT_EQ(field.locate(0, {1.9, 0.2, 0}), 1);
    EXPECT_EQ(field.locate(0, {1.2, 0.8, 0}), 2);
    // Slightly off the patch: the nearest element.
    EXPECT_EQ(field.locate(0, {-0.01, 0.5, 0}), 0);
    EXPECT_EQ(field.locate(0, {2.5, 0.1, 0}), 1);
    // A patch with no elements, and no patch at all.
    EXPECT_EQ(field.locate(1, {0.2, 0.2, 1}), -1);
    EXPECT_EQ(field.locate(7, {0.2, 0.2, 1}), -1);
}

TEST(SolutionField, FlatReturnsElementValue) {
    Fixture f;
    SolutionField field(f.scene, f.sol);
    EXPECT_EQ(field.flat(0, {0.3, 0.3, 0}), Color(1.0));
    EXPECT_EQ(field.flat(0, {1.9, 0.1, 0}), Color(2.0));
    EXPECT_EQ(field.flat(0, {1.1, 0.9, 0}), Color(3.0));
    EXPECT_EQ(field.flat(1, {0.2, 0.2, 1}), Color(0.0));
}

TEST(SolutionField, SmoothReproducesLinearFieldsOnTrianglesAndQuads) {
    Fixture f;
    SolutionField field(f.scene, f.sol);
    Rng rng(7);
    for (int i = 0; i < 1000; ++i) {
        const Vec3 p(2.0 * rng.uniform(), rng.uniform(), 0.0);
        const Color got = field.smooth(0, p), want = linearField(p);
        for (int c = 0; c < 3; ++c) ASSERT_NEAR(got[c], want[c], 1e-9) << p.x << " " << p.y;
    }
    // Vertices and edges exactly.
    for (const Vec3& v : f.sol.vertices) {
        const Color got = field.smooth(0, v);
        EXPECT_NEAR(got.x, linearField(v).x, 1e-12);
    }
    EXPECT_NEAR(field.smooth(0, {1.0, 0.5, 0}).y, linearField({1.0, 0.5, 0}).y, 1e-12);
}

TEST(SolutionField, SliversOfNoAreaAreNotLocatedAndGiveNoNaN) {
    // A display mesh can hold triangles whose corners are collinear, two of
    // them at one place (seen on room-boxes-6 by hierarchical-dm): such an
    // element "contains" every point of its line, and mean value coordinates
    // of a point on that line beyond it were 0 / 0 (issue 11: NaN when one
    // solution was interpolated at another's vertices).
    Fixture f;
    MeshSolution s;
    s.method = "test";
    s.vertices = f.sol.vertices;
    s.vertices.push_back({0.5, 0, 0});
    s.vertices.push_back({1.0, 0, 0});  // a second vertex where vertex 1 is
    const std::array<std::uint32_t, 3> sliver{0, 6, 7};
    s.addElement(sliver, 0, 3, Color(9.0));  // first, so a scan meets it first
    for (std::size_t e = 0; e < f.sol.size(); ++e) {
        const auto o = f.sol.cornerOffset[e];
        s.addElement(
            std::span<const std::uint32_t>(f.sol.corners.data() + o, f.sol.cornerOffset[e + 1] - o),
            0, f.sol.level[e], f.sol.radiosity[e]);
    }
    for (const Vec3& v : s.vertices) s.vertexRadiosity.push_back(linearField(v));
    SolutionField field(f.scene, s);
    for (const Vec3 p : {Vec3(1.5, 0, 0), Vec3(0.25, 0, 0), Vec3(1.2, 0.3, 0)}) {
        const Color got = field.smooth(0, p), want = linearField(p);
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(got[c], want[c], 1e-9) << p.x << " " << p.y;
        EXPECT_NE(field.locate(0, p), 0);
    }
    // Mean value coordinates of a point on an edge's line beyond the edge.
    const std::array<Vec2, 3> line{Vec2(0, 0), Vec2(1, 0), Vec2(1, 0)};
    const std::array<Color, 3> v{Color(1.0), Color(2.0), Color(3.0)};
    EXPECT_TRUE(std::isfinite(meanValueInterpolate(line, v, Vec2(2, 0)).x));
}

TEST(SolutionField, SmoothWithoutVertexValuesAveragesElements) {
    Fixture f;
    f.sol.vertexRadiosity.clear();
    SolutionField field(f.scene, f.sol);
    // Vertex 0 belongs to the quad only.
    EXPECT_NEAR(field.smooth(0, {0, 0, 0}).x, 1.0, 1e-12);
}

TEST(MeanValueCoordinates, LinearPrecisionOnPentagon) {
    const std::vector<Vec2> poly = {{0, 0}, {2, -0.5}, {3, 1}, {1.5, 2.5}, {-0.5, 1.5}};
    auto fn = [](Vec2 q) { return Color(3 * q.x - q.y + 1, q.y, -2 * q.x); };
    std::vector<Color> vals;
    for (Vec2 q : poly) vals.push_back(fn(q));
    std::vector<Vec2> rev(poly.rbegin(), poly.rend());
    std::vector<Color> revVals(vals.rbegin(), vals.rend());
    Rng rng(3);
    int tested = 0;
    while (tested < 500) {
        const Vec2 q(-0.5 + 3.5 * rng.uniform(), -0.5 + 3.0 * rng.uniform());
        // Only inside points.
        bool inside = true;
        for (std::size_t i = 0; i < poly.size(); ++i)
            if (cross2(poly[(i + 1) % poly.size()] - poly[i], q - poly[i]) <= 0) inside = false;
        if (!inside) continue;
        ++tested;
        const Color a = meanValueInterpolate(poly, vals, q);
        const Color b = meanValueInterpolate(rev, revVals, q);
        for (int c = 0; c < 3; ++c) {
            ASSERT_NEAR(a[c], fn(q)[c], 1e-9);
            ASSERT_NEAR(b[c], fn(q)[c], 1e-9);
        }
    }
}

}  // namespace
}  // namespace hrad
