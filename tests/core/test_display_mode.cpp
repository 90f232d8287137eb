// The display mode per patch: cost model, error, choice, the hook for
// higher-order displays.
#include <hrad/core/display_mode.h>
#include <hrad/core/error.h>

#include <gtest/gtest.h>

namespace hrad {
namespace {

// Two unit squares side by side, each meshed as n x n quads with vertex
// radiosity f(x, y): patch 0 carries a linear ramp, patch 1 a sharp step
// across x = 1.5 (one element wide).
struct Fixture {
    Scene scene;
    MeshSolution sol;
    explicit Fixture(int n) {
        scene.materials.push_back(Material{"white", Color(0.5), Color(0.0), false});
        scene.addPatch({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, 0);
        scene.addPatch({{1, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}}, 0);
        for (int p = 0; p < 2; ++p) {
            const auto base = std::uint32_t(sol.vertices.size());
            for (int j = 0; j <= n; ++j)
                for (int i = 0; i <= n; ++i) {
                    const Vec3 v(p + double(i) / n, double(j) / n, 0.0);
                    sol.vertices.push_back(v);
                    const double b = p == 0 ? 1.0 + v.x + 0.5 * v.y : (v.x < 1.5 ? 1.0 : 10.0);
                    sol.vertexRadiosity.push_back(Color(b * kPi));
                }
            for (int j = 0; j < n; ++j)
                for (int i = 0; i < n; ++i) {
                    const std::uint32_t a = base + std::uint32_t(j * (n + 1) + i);
                    const std::array<std::uint32_t, 4> q{a, a + 1, a + std::uint32_t(n) + 2,
                                                         a + std::uint32_t(n) + 1};
                    sol.addElement(q, p, 0, Color(1.0));
                }
        }
    }
};

TEST(DisplayMode, VertexCostIsTheTrianglesOfTheMesh) {
    const Fixture f(8);
    const DisplayPlan plan = vertexDisplay(f.scene, f.sol, 0.125);
    EXPECT_EQ(plan.triangles(), 2u * 8 * 8 * 2);
    EXPECT_DOUBLE_EQ(plan.cost(), double(plan.triangles()));
    EXPECT_EQ(plan.count(DisplayMode::Vertex), 2u);
    EXPECT_EQ(plan.texels(), 0u);
}

TEST(DisplayMode, TextureCostIsPolygonTrianglesPlusWeightedTexels) {
    const Fixture f(8);
    const SolutionField field(f.scene, f.sol);
    const TextureAtlasOptions atlas{0.1 / std::sqrt(5.0), 2, 256};  // texel 0.1: 11 + 4 a side
    const DisplayPlan plan =
        textureDisplay(f.scene, f.sol, solutionRadiance(f.scene, field, true), atlas, 0.125);
    ASSERT_EQ(plan.count(DisplayMode::Texture), 2u);
    EXPECT_EQ(plan.triangles(), 4u);
    EXPECT_EQ(plan.texels(), 2u * 15 * 15);
    EXPECT_DOUBLE_EQ(plan.cost(), 4.0 + 0.125 * 2 * 15 * 15);
    // The ramp is linear: the texture reproduces it; the step it cannot.
    EXPECT_LT(plan.chosen[0].error, 1e-9);
    EXPECT_GT(plan.chosen[1].error, 0.05);
}

// The fixture's 16 x 16 meshes, textures from 0.02 texel spacing, 1%.
struct Choice : Fixture {
    SolutionField field{scene, sol};
    PatchFieldFn radiance = solutionRadiance(scene, field, true);
    TextureAtlasOptions atlas{0.02 / std::sqrt(5.0), 2, 256};
    DisplayChoiceOptions o{0.01};
    Choice() : Fixture(16) {}
};

TEST(DisplayMode, ChoiceMeetsTheToleranceAtTheLowestCost) {
    Choice c;
    const DisplayPlan plan = chooseDisplayModes(c.scene, c.sol, c.radiance, c.atlas, c.o);
    // The ramp: the coarsest texture (2 x 2 texels reproduce a linear field).
    EXPECT_EQ(plan.chosen[0].mode, DisplayMode::Texture);
    EXPECT_EQ(plan.chosen[0].texels, 6u * 6);
    // The step needs the fine mesh at 1%.
    EXPECT_EQ(plan.chosen[1].mode, DisplayMode::Vertex);
    EXPECT_EQ(plan.chosen[1].triangles, 16u * 16 * 2);
    for (const DisplayCandidate& d : plan.chosen) EXPECT_LE(d.error, c.o.tolerance);
    EXPECT_LT(plan.cost(), vertexDisplay(c.scene, c.sol, c.o.texelCost).cost());
    // The shading follows the plan: the ramp from its texture, exactly.
    const ShadeFn shade = plan.shade(c.scene, [](int, Vec3) { return Color(-1.0); });
    EXPECT_NEAR(shade(0, Vec3(0.3, 0.7, 0)).x, 1.0 + 0.3 + 0.35, 1e-9);
    EXPECT_EQ(shade(1, Vec3(1.3, 0.7, 0)).x, -1.0);
    // A loose tolerance lets the step go to a texture too.
    c.o.tolerance = 10.0;
    const DisplayPlan loose = chooseDisplayModes(c.scene, c.sol, c.radiance, c.atlas, c.o);
    EXPECT_EQ(loose.count(DisplayMode::Texture), 2u);
    const nlohmann::json j = loose.toJson();
    EXPECT_EQ(j["patches"]["texture"], 2);
    EXPECT_EQ(j["modes"][1], "texture");
    EXPECT_DOUBLE_EQ(j["cost"].get<double>(), loose.cost());
}

TEST(DisplayMode, HigherOrderDisplaysPlugIn) {
    Choice c;
    // Two displays at 12 triangles and 64 nodes a patch (cost 20): one exact
    // on the step patch and 10% too bright on the ramp, one 10% too bright
    // everywhere; a third, at 2 triangles and 16 nodes (cost 4, below the
    // ramp's coarsest texture, 6.5), only exact on the ramp.
    auto scaled = [&](double ramp, double step) {
        return [&c, ramp, step](int patch, Vec2 uv) {
            return c.radiance(patch, uv) * (patch == 0 ? ramp : step);
        };
    };
    std::vector<HigherOrderDisplay> ho{{scaled(1.1, 1.0), {12, 12}, {64, 64}},
                                       {scaled(1.1, 1.1), {12, 12}, {64, 64}},
                                       {scaled(1.0, 1.0), {2, 0}, {16, 0}}};
    const DisplayPlan plan =
        chooseDisplayModes(c.scene, c.sol, c.radiance, c.atlas, c.o, std::move(ho));
    EXPECT_EQ(plan.chosen[0].mode, DisplayMode::HigherOrder);
    EXPECT_EQ(plan.chosen[0].level, 2);
    EXPECT_EQ(plan.chosen[0].triangles, 2u);
    EXPECT_EQ(plan.chosen[0].nodes, 16u);
    EXPECT_EQ(plan.chosen[1].mode, DisplayMode::HigherOrder);
    EXPECT_EQ(plan.chosen[1].level, 0);
    EXPECT_LT(plan.chosen[1].error, 1e-12);
    EXPECT_DOUBLE_EQ(plan.cost(), 24.0);
    const nlohmann::json j = plan.toJson();
    EXPECT_EQ(j["patches"]["higher_order"], 2);
    EXPECT_EQ(j["higher_order_displays"][0], 2);
    EXPECT_EQ(j["texture_levels"][0], -1);
    // The image shows the chosen display's field, not the vertex colours.
    const ShadeFn shade = plan.shade(c.scene, [](int, Vec3) { return Color(-1.0); });
    const Vec3 x(1.25, 0.5, 0.0);
    EXPECT_NEAR(shade(1, x).x,
                c.radiance(1, c.scene.patches[1].frame.toLocal(x)).x, 1e-12);
    // Costs must come per patch.
    EXPECT_THROW(chooseDisplayModes(c.scene, c.sol, c.radiance, c.atlas, c.o,
                                    {{c.radiance, {1}, {1}}}),
                 Error);
}

TEST(DisplayMode, BadOptionsNameTheOption) {
    const Fixture f(4);
    const SolutionField field(f.scene, f.sol);
    const PatchFieldFn radiance = solutionRadiance(f.scene, field, true);
    auto message = [&](DisplayChoiceOptions o) {
        try {
            chooseDisplayModes(f.scene, f.sol, radiance, {}, o);
        } catch (const Error& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    EXPECT_NE(message({-0.1, 0.125, 10}).find("--display-tolerance"), std::string::npos);
    EXPECT_NE(message({std::nan(""), 0.125, 10}).find("--display-tolerance"), std::string::npos);
    EXPECT_NE(message({0.02, -1.0, 10}).find("--texel-cost"), std::string::npos);
    EXPECT_NE(message({0.02, kInf, 10}).find("--texel-cost"), std::string::npos);
}

}  // namespace
}  // namespace hrad
