// Lagrange cells evaluated at points of their patch: the interpolant of the
// cell that holds the point reproduces polynomials of the cell's degree.
#include <hrad/core/error.h>
#include <hrad/core/lagrange_field.h>

#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace hrad {
namespace {

// A degree-p field on the unit square patch: two quads (the left half, split
// at x = 0.5 by a slanted edge so that the map is bilinear, not affine) and
// the right part as two triangles.
double field(Vec2 x, int p) {
    double f = 1.0 + 0.5 * x.x - 0.25 * x.y;
    if (p >= 2) f += 0.7 * x.x * x.y - 0.3 * x.y * x.y;
    if (p >= 3) f += 0.2 * x.x * x.x * x.x - 0.4 * x.x * x.y * x.y;
    return f;
}

struct Mesh {
    Scene scene;
    LagrangeMesh m;
    explicit Mesh(int p, bool quadsOnly = false) {
        scene.materials.push_back(Material{"white", Color(0.5), Color(0.0), false});
        scene.addPatch({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, 0);
        m.degree = p;
        const Frame& f = scene.patches[0].frame;
        std::vector<Color> value;
        std::vector<double> patchId;
        auto addCell = [&](bool quad, std::vector<Vec2> corner) {
            const int n = quad ? (p + 1) * (p + 1) : (p + 1) * (p + 2) / 2;
            const std::size_t base = m.points.size();
            m.points.resize(base + std::size_t(n));
            value.resize(base + std::size_t(n));
            for (int j = 0; j <= p; ++j)
                for (int i = 0; i <= (quad ? p : p - j); ++i) {
                    Vec2 x;
                    if (quad) {
                        const double s = -1.0 + 2.0 * i / p, t = -1.0 + 2.0 * j / p;
                        x = 0.25 * ((1 - s) * (1 - t) * corner[0] + (1 + s) * (1 - t) * corner[1] +
                                    (1 + s) * (1 + t) * corner[2] + (1 - s) * (1 + t) * corner[3]);
                    } else {
                        x = corner[0] + (double(i) / p) * (corner[1] - corner[0]) +
                            (double(j) / p) * (corner[2] - corner[0]);
                    }
                    const std::size_t v =
                        base + std::size_t(quad ? lagrangeQuadNode(i, j, p)
                                                : lagrangeTriangleNode(i, j, p));
                    // The patch frame's own coordinates of the world point.
                    m.points[v] = f.toWorld(x);
                    value[v] = Color(field(x, p));
                }
            for (int v = 0; v < n; ++v) m.connectivity.push_back(std::uint32_t(base + v));
            m.offsets.push_back(std::uint32_t(m.connectivity.size()));
            m.quad.push_back(quad ? 1 : 0);
            patchId.push_back(0.0);
        };
        const Vec2 a = f.toLocal({0, 0, 0}), b = f.toLocal({1, 0, 0}), c = f.toLocal({1, 1, 0}),
                   d = f.toLocal({0, 1, 0});
        const Vec2 m0 = 0.6 * a + 0.4 * b, m1 = 0.5 * d + 0.5 * c;  // slanted split
        const Vec2 mid = 0.5 * (a + d);
        addCell(true, {a, m0, 0.5 * (m0 + m1), mid});
        addCell(true, {mid, 0.5 * (m0 + m1), m1, d});
        if (quadsOnly) {
            addCell(true, {m0, b, c, m1});
        } else {
            addCell(false, {m0, b, c});
            addCell(false, {m0, c, m1});
        }
        m.pointData.push_back(DataArray::colors("radiosity", value));
        m.cellData.push_back(DataArray::scalar("patch_id", patchId));
    }
};

class LagrangeFieldTest : public ::testing::TestWithParam<int> {};

TEST_P(LagrangeFieldTest, ReproducesPolynomialsOfItsDegree) {
    const int p = GetParam();
    const Mesh mesh(p);
    const LagrangeField lf(mesh.scene, mesh.m);
    const Frame& f = mesh.scene.patches[0].frame;
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    double worst = 0.0;
    for (int k = 0; k < 2000; ++k) {
        const Vec3 x(u(rng), u(rng), 0.0);
        const Vec2 uv = f.toLocal(x);
        const std::optional<Color> b = lf.radiosity(0, uv);
        ASSERT_TRUE(b);
        worst = std::max(worst, std::abs(b->x - field(uv, p)));
    }
    EXPECT_LT(worst, 1e-10);
    // At the corners (on cell edges) too.
    for (const Vec3 x : {Vec3(0, 0, 0), Vec3(1, 1, 0), Vec3(0.6, 0, 0), Vec3(0.5, 1, 0)})
        EXPECT_NEAR(lf.radiosity(0, f.toLocal(x))->x, field(f.toLocal(x), p), 1e-10);
    // Cost: 2 quads of 2 triangles and (p+1)^2 nodes, 2 triangles of 1 and
    // (p+1)(p+2)/2.
    EXPECT_EQ(lf.triangles(0), 6u);
    EXPECT_EQ(lf.nodes(0), std::size_t(2 * (p + 1) * (p + 1) + (p + 1) * (p + 2)));
    EXPECT_EQ(lf.cells(0), 4u);
}

INSTANTIATE_TEST_SUITE_P(Degrees, LagrangeFieldTest, ::testing::Values(1, 2, 3));

TEST(LagrangeField, NodeCountsMustMatchTheDegree) {
    const Mesh quadratic(2, true);
    LagrangeMesh linear = quadratic.m;
    linear.degree = 1;
    EXPECT_THROW(LagrangeField(quadratic.scene, linear), Error);
}

TEST(LagrangeField, PatchesWithoutCellsAreNotCovered) {
    Mesh mesh(2);
    mesh.scene.addPatch({{0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}}, 0);
    const LagrangeField lf(mesh.scene, mesh.m);
    EXPECT_TRUE(lf.covers(0));
    EXPECT_FALSE(lf.covers(1));
    EXPECT_FALSE(lf.radiosity(1, Vec2(0.5)));
    EXPECT_EQ(lf.triangles(1), 0u);
}

}  // namespace
}  // namespace hrad
