// The uniform method end to end: MeshSolution content, stats, limits, units.
#include <hrad/core/builtin_scenes.h>
#include <hrad/core/error.h>
#include <hrad/core/visibility.h>
#include <hrad/solvers/uniform_method.h>

#include <gtest/gtest.h>

#include <numeric>

using namespace hrad;
using namespace hrad::solvers;

namespace {

const DataArray* findArray(const MeshSolution& sol, const std::string& name) {
    for (const DataArray& a : sol.extraCellData)
        if (a.name == name) return &a;
    return nullptr;
}

}  // namespace

TEST(UniformMethod, SolutionAndStats) {
    const Scene s = builtinScene("cornell");
    const Visibility vis(s);
    UniformMethodOptions o;
    o.mesh.elementsPerPatch = 4;
    const MeshSolution sol = solveUniform(s, vis, o);
    const std::size_t n = sol.size();
    EXPECT_EQ(sol.method, "uniform");
    EXPECT_EQ(n, 80u);
    EXPECT_EQ(sol.cornerOffset.size(), n + 1);
    EXPECT_EQ(sol.radiosity.size(), n);
    EXPECT_EQ(sol.level, std::vector<int>(n, 0));
    EXPECT_EQ(sol.vertexRadiosity.size(), sol.vertices.size());
    double area = 0.0, patchArea = 0.0;
    for (double a : sol.area) area += a;
    for (const Patch& p : s.patches) patchArea += p.area;
    EXPECT_NEAR(area, patchArea, 1e-9 * patchArea);
    ASSERT_NE(findArray(sol, "form_factor_row_sum"), nullptr);

    const nlohmann::json& st = sol.stats;
    for (const char* key :
         {"elements", "form_factors", "rays", "iterations", "residual", "residual_history",
          "energy", "timings", "parameters", "solver", "form_factor_method", "matrix_bytes"})
        EXPECT_TRUE(st.contains(key)) << key;
    EXPECT_EQ(st["elements"], n);
    EXPECT_GT(st["rays"].get<std::uint64_t>(), 0u);
    EXPECT_TRUE(st["converged"].get<bool>());
    EXPECT_LT(st["residual"].get<double>(), o.solver.tolerance);
    EXPECT_LT(st["energy"]["relative_imbalance"].get<double>(), 1e-3);
    EXPECT_EQ(st["parameters"]["solver"]["solver"], "gauss-seidel");
    EXPECT_EQ(st["parameters"]["form_factors"]["shadow_rays"], 16);
    EXPECT_TRUE(st["timings"].contains("form factors"));
}

TEST(UniformMethod, HemicubeFurnace) {
    // The hemicube's rows sum to its total delta form factor (minus pixels
    // lost through edges), read back from the form_factor_row_sum array; the
    // furnace answer then lies between E / (1 - rho s_min) and E / (1 - rho s_max).
    const double rho = 0.5;
    const Scene s = furnaceScene(1.0, Color(rho), Color(1.0 / kPi));
    const Visibility vis(s);
    UniformMethodOptions o;
    o.mesh.elementsPerPatch = 4;
    o.formFactors.method = FormFactorMethod::Hemicube;
    o.formFactors.hemicubeResolution = 32;
    o.solver.tolerance = 1e-10;
    const MeshSolution sol = solveUniform(s, vis, o);
    const DataArray* rows = findArray(sol, "form_factor_row_sum");
    ASSERT_NE(rows, nullptr);
    const auto [smin, smax] = std::minmax_element(rows->values.begin(), rows->values.end());
    EXPECT_NEAR(*smax, 1.0, 1e-3);
    for (const Color& b : sol.radiosity) {
        EXPECT_GE(b.x, 1.0 / (1.0 - rho * *smin) - 1e-6);
        EXPECT_LE(b.x, 1.0 / (1.0 - rho * *smax) + 1e-6);
    }
}

TEST(UniformMethod, MemoryLimitRefusal) {
    const Scene s = builtinScene("cornell");
    const Visibility vis(s);
    UniformMethodOptions o;
    o.mesh.elementsPerPatch = 36;
    o.formFactors.memoryLimit = std::size_t(1) << 20;
    try {
        solveUniform(s, vis, o);
        FAIL() << "no error";
    } catch (const Error& e) {
        EXPECT_NE(std::string(e.what()).find("--max-memory"), std::string::npos) << e.what();
    }
    // The transpose that Southwell builds counts against the limit too: at the
    // smallest limit (in steps of 1.25) that Gauss-Seidel accepts, Southwell,
    // which needs half as much again, is refused.
    o.mesh.elementsPerPatch = 4;
    std::size_t limit = std::size_t(16) << 10;
    for (;; limit = limit * 5 / 4) {
        o.formFactors.memoryLimit = limit;
        try {
            solveUniform(s, vis, o);
            break;
        } catch (const Error&) {
        }
    }
    o.solver.kind = SolverKind::Southwell;
    EXPECT_THROW(solveUniform(s, vis, o), Error);
    o.formFactors.memoryLimit = 2 * limit;
    EXPECT_NO_THROW(solveUniform(s, vis, o));
}

TEST(UniformMethod, SameAnswerInMetresAndMillimetres) {
    // Every tolerance is relative to the scene size, so scaling the Cornell
    // box from mm to m changes nothing but rounding.
    const Scene mm = builtinScene("cornell");
    Scene m = mm;
    scaleScene(m, 1e-3);
    const Visibility visMm(mm), visM(m);
    UniformMethodOptions o;
    o.mesh.elementsPerPatch = 4;
    o.solver.tolerance = 1e-10;
    const MeshSolution a = solveUniform(mm, visMm, o);
    const MeshSolution b = solveUniform(m, visM, o);
    ASSERT_EQ(a.size(), b.size());
    double diff = 0.0, total = 0.0;
    for (std::size_t e = 0; e < a.size(); ++e) {
        diff += a.area[e] * glm::length(a.radiosity[e] - b.radiosity[e]);
        total += a.area[e] * glm::length(a.radiosity[e]);
    }
    EXPECT_LT(diff / total, 1e-6);
    EXPECT_EQ(a.stats["iterations"], b.stats["iterations"]);
}

TEST(UniformMethod, ProgressiveSolution) {
    const Scene s = builtinScene("cornell");
    const Visibility vis(s);
    ProgressiveMethodOptions o;
    o.mesh.elementsPerPatch = 4;
    o.shooting.tolerance = 1e-2;
    const MeshSolution sol = solveProgressive(s, vis, o);
    EXPECT_EQ(sol.size(), 80u);
    EXPECT_LT(sol.stats["residual"].get<double>(), 1e-2);
    EXPECT_LT(sol.stats["energy"]["relative_imbalance"].get<double>(), 1e-12);
    EXPECT_TRUE(sol.stats["ambient_applied"].get<bool>());
    ASSERT_NE(findArray(sol, "unshot"), nullptr);
}
