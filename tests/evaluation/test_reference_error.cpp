#include <hrad/core/lagrange_vtu.h>
#include <hrad/core/output_dir.h>
#include <hrad/core/vtk_io.h>
#include <hrad/evaluation/reference_error.h>

#include <gtest/gtest.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <functional>

using namespace hrad;
using namespace hrad::evaluation;
namespace fs = std::filesystem;

namespace {

/// A 2 x 1 rectangle in the plane z = 0, facing +z, split at x = 1 into two
/// unit squares (elements 0 and 1).
struct TwoSquares {
    Scene scene;
    MeshSolution sol;
    TwoSquares() {
        scene.materials.push_back({"grey", Color(0.5), Color(0.0)});
        scene.addPatch({{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {0, 1, 0}}, 0);
        sol.method = "test";
        sol.vertices = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 1, 0}, {1, 1, 0}, {2, 1, 0}};
        const std::uint32_t left[4] = {0, 1, 4, 3}, right[4] = {1, 2, 5, 4};
        sol.addElement(left, 0, 1, Color(0.0));
        sol.addElement(right, 0, 1, Color(0.0));
    }
};

/// Degree-1 Lagrange quads over TwoSquares' elements, element e's field f(e, x).
LagrangeMesh linearCells(const std::function<Color(int, Vec3)>& f) {
    LagrangeMesh m;
    m.degree = 1;
    std::vector<Color> value;
    for (int e = 0; e < 2; ++e) {
        const std::size_t base = m.points.size();
        m.points.resize(base + 4);
        value.resize(base + 4);
        for (int j = 0; j <= 1; ++j)
            for (int i = 0; i <= 1; ++i) {
                const std::size_t v = base + std::size_t(lagrangeQuadNode(i, j, 1));
                m.points[v] = Vec3(e + i, j, 0.0);
                value[v] = f(e, m.points[v]);
            }
        for (std::uint32_t v = 0; v < 4; ++v) m.connectivity.push_back(std::uint32_t(base) + v);
        m.offsets.push_back(std::uint32_t(m.connectivity.size()));
        m.quad.push_back(1);
    }
    m.pointData.push_back(DataArray::colors("radiosity", value));
    m.cellData.push_back(DataArray::scalar("patch_id", {0.0, 0.0}));
    return m;
}

/// Reference points on a grid inside the rectangle (off the element edge),
/// with the values of f(element, x).
ReferenceInput gridReference(const std::function<Color(int, Vec3)>& f) {
    ReferenceInput in;
    in.file = "grid";
    for (int a = 0; a < 8; ++a)
        for (int b = 0; b < 4; ++b) {
            const Vec3 x(0.13 + 0.25 * a, 0.11 + 0.25 * b, 0.0);
            in.points.push_back({x, Vec3(0, 0, 1), 0});
            in.values.push_back(f(x.x < 1.0 ? 0 : 1, x));
        }
    return in;
}

/// The mesh's element means and vertex values: f averaged over the elements
/// that share each vertex (what a basis's vertex values are).
void fillFromField(MeshSolution& sol, const std::function<Color(int, Vec3)>& f) {
    sol.radiosity = {f(0, {0.5, 0.5, 0.0}), f(1, {1.5, 0.5, 0.0})};
    sol.vertexRadiosity.assign(sol.vertices.size(), Color(0.0));
    for (std::size_t v = 0; v < sol.vertices.size(); ++v) {
        const Vec3 x = sol.vertices[v];
        const bool inLeft = x.x <= 1.0, inRight = x.x >= 1.0;
        Color s(0.0);
        s += inLeft ? f(0, x) : Color(0.0);
        s += inRight ? f(1, x) : Color(0.0);
        sol.vertexRadiosity[v] = s / double(int(inLeft) + int(inRight));
    }
}

nlohmann::json compare(const TwoSquares& t, const ReferenceInput& in, const LagrangeMesh& m) {
    const fs::path dir = fs::temp_directory_path() /
                         ("hrad-referr-" + std::to_string(getpid()) + "-" +
                          ::testing::UnitTest::GetInstance()->current_test_info()->name());
    OutputDir out(dir);
    nlohmann::json j = compareWithReference(t.scene, t.sol, in, 0.0, out, &m);
    return j;
}

}  // namespace

TEST(ReferenceError, BasisFieldIsExactForAPiecewiseLinearField) {
    // A field that is linear on each element and jumps across the shared
    // edge (as a Galerkin solution may): the basis field reproduces it at
    // every point, while the vertex values average the two sides at the
    // edge and smooth the jump.
    auto f = [](int e, Vec3 x) {
        return e == 0 ? Color(1.0 + x.x + 0.5 * x.y) : Color(3.0 + x.x - 0.25 * x.y);
    };
    TwoSquares t;
    fillFromField(t.sol, f);
    const ReferenceInput in = gridReference(f);
    const LagrangeMesh m = linearCells(f);
    const std::vector<Color> b = basisFieldAt(t.scene, m, in.points);
    ASSERT_EQ(b.size(), in.values.size());
    for (std::size_t i = 0; i < b.size(); ++i)
        EXPECT_NEAR(b[i].x, in.values[i].x, 1e-12 * (1.0 + in.values[i].x)) << i;
    const nlohmann::json j = compare(t, in, m);
    ASSERT_TRUE(j.contains("basis"));
    ASSERT_TRUE(j.contains("basis_non_emitting"));
    EXPECT_LT(j["basis"]["luminance"]["l2"].get<double>(), 1e-12);
    EXPECT_LT(j["basis_non_emitting"]["luminance"]["l2"].get<double>(), 1e-12);
    EXPECT_GT(j["vertex"]["luminance"]["l2"].get<double>(), 0.05);
}

TEST(ReferenceError, BasisFieldMatchesTheVertexValuesOfAContinuousLinearField) {
    // One linear field over both elements: vertex averaging changes nothing,
    // and the two errors agree (both zero).
    auto f = [](int, Vec3 x) { return Color(2.0 + x.x - 0.5 * x.y); };
    TwoSquares t;
    fillFromField(t.sol, f);
    const ReferenceInput in = gridReference(f);
    const nlohmann::json j = compare(t, in, linearCells(f));
    EXPECT_LT(j["basis"]["luminance"]["l2"].get<double>(), 1e-12);
    EXPECT_LT(j["vertex"]["luminance"]["l2"].get<double>(), 1e-9);
}

TEST(ReferenceError, NoBasisFieldWithoutABasis) {
    auto f = [](int, Vec3) { return Color(1.0); };
    TwoSquares t;
    fillFromField(t.sol, f);
    const ReferenceInput in = gridReference(f);
    const fs::path dir = fs::temp_directory_path() / ("hrad-referr-none-" + std::to_string(getpid()));
    OutputDir out(dir);
    const nlohmann::json j = compareWithReference(t.scene, t.sol, in, 0.0, out);
    EXPECT_FALSE(j.contains("basis"));
    EXPECT_TRUE(j.contains("vertex"));
}
