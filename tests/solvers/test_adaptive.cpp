// Adaptive subdivision with substructuring (Cohen, Greenberg, Immel, Brock 1986).
#include <hrad/core/builtin_scenes.h>
#include <hrad/core/error.h>
#include <hrad/core/visibility.h>
#include <hrad/solvers/adaptive.h>
#include <hrad/solvers/uniform_method.h>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <numeric>

using namespace hrad;
using namespace hrad::solvers;

namespace {

// A patch's radiosity is the area-weighted average of its elements' (the
// patch factors are the area-weighted averages of the element rows).
void expectSubstructuringIdentity(const AdaptiveResult& r, double tol) {
    std::vector<Color> sum(r.patches, Color(0.0));
    std::vector<double> area(r.patches, 0.0);
    for (std::size_t e = 0; e < r.elements.size(); ++e) {
        sum[r.coarsePatch[e]] += r.elements.area[e] * r.radiosity[e];
        area[r.coarsePatch[e]] += r.elements.area[e];
    }
    for (std::size_t p = 0; p < r.patches; ++p)
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(sum[p][c] / area[p], r.patchRadiosity[p][c],
                        tol * (1.0 + r.patchRadiosity[p][c]))
                << "patch " << p;
}

double totalArea(const Scene& s) {
    double a = 0.0;
    for (const Patch& p : s.patches) a += p.area;
    return a;
}

}  // namespace

TEST(Adaptive, Furnace) {
    // Uniform radiosity: nothing to split, B = E / (1 - rho) up to the row-sum
    // error of the factors (each within the quadrature tolerance d).
    const double rho = 0.5;
    const Scene s = furnaceScene(1.0, Color(rho), Color(1.0 / kPi));
    const Visibility vis(s);
    AdaptiveOptions o;
    o.tolerance = 1e-10;
    const AdaptiveResult r = solveSubstructured(s, vis, o);
    EXPECT_EQ(r.passes, 1);
    EXPECT_EQ(r.patches, 24u);
    EXPECT_EQ(r.elements.size(), 96u);
    const double d = o.quadratureTolerance;
    const double lo = 1.0 / (1.0 - rho * (1.0 - d)), hi = 1.0 / (1.0 - rho * (1.0 + d));
    for (const Color& b : r.radiosity) {
        EXPECT_GE(b.x, lo);
        EXPECT_LE(b.x, hi);
    }
    expectSubstructuringIdentity(r, 1e-8);
    EXPECT_LT(r.energy.relativeImbalance, 2 * d);
}

TEST(Adaptive, CornellRefinesWhereRadiosityVaries) {
    const Scene s = builtinScene("cornell");
    const Visibility vis(s);
    AdaptiveOptions o;
    o.maxElements = 1200;
    o.maxPasses = 4;
    int calls = 0;
    const AdaptiveResult r = solveSubstructured(s, vis, o, [&](int pass, const AdaptiveResult& a) {
        EXPECT_EQ(pass, calls++);
        EXPECT_EQ(a.elements.size(), a.elementsPerPass.back());
    });
    EXPECT_EQ(calls, r.passes);
    ASSERT_GE(r.passes, 2);
    for (std::size_t k = 1; k < r.elementsPerPass.size(); ++k)
        EXPECT_GT(r.elementsPerPass[k], r.elementsPerPass[k - 1]);
    EXPECT_LE(r.elements.size(), o.maxElements);
    EXPECT_GT(*std::max_element(r.level.begin(), r.level.end()), o.initialLevels);
    EXPECT_EQ(r.elements.size(), r.radiosity.size());
    const double area = std::accumulate(r.elements.area.begin(), r.elements.area.end(), 0.0);
    EXPECT_NEAR(area, totalArea(s), 1e-9 * totalArea(s));
    expectSubstructuringIdentity(r, 1e-5);
    // Substructuring is not exactly conservative (elements gather from patches
    // without the reverse factors), but close.
    EXPECT_LT(r.energy.relativeImbalance, 2e-2);
    EXPECT_GT(r.rays, 0u);
}

TEST(Adaptive, OneLevelIsTheUniformMethod) {
    // With elements = patches and no occlusion term the element-to-patch
    // factors are the uniform matrix's, so both methods solve one system.
    const Scene s = builtinScene("cornell");
    const Visibility vis(s);
    AdaptiveOptions o;
    o.initialLevels = 0;
    o.maxPasses = 1;
    o.shadowRays = 0;
    o.tolerance = 1e-10;
    const AdaptiveResult a = solveSubstructured(s, vis, o);
    UniformMethodOptions u;
    u.mesh = o.coarse;
    u.formFactors.shadowRays = 0;
    u.solver.kind = SolverKind::Direct;
    const MeshSolution b = solveUniform(s, vis, u);
    ASSERT_EQ(a.radiosity.size(), b.radiosity.size());
    for (std::size_t e = 0; e < b.size(); ++e)
        for (int c = 0; c < 3; ++c)
            EXPECT_NEAR(a.radiosity[e][c], b.radiosity[e][c], 1e-6 * (1.0 + b.radiosity[e][c]));
}

TEST(Adaptive, IdenticalForAnyThreadCount) {
    const Scene s = builtinScene("cornell");
    const Visibility vis(s);
    AdaptiveOptions o;
    o.maxElements = 600;
    o.maxPasses = 3;
    AdaptiveResult a, b;
    {
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 1);
        a = solveSubstructured(s, vis, o);
    }
    {
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 2);
        b = solveSubstructured(s, vis, o);
    }
    EXPECT_EQ(a.radiosity, b.radiosity);
    EXPECT_EQ(a.elements.points, b.elements.points);
    EXPECT_EQ(a.rays, b.rays);
}

TEST(Adaptive, MemoryLimitIsRefusedUpFront) {
    const Scene s = builtinScene("cornell");
    const Visibility vis(s);
    AdaptiveOptions o;
    o.memoryLimit = 1 << 16;
    const std::uint64_t rays = vis.raysCast();
    EXPECT_THROW(solveSubstructured(s, vis, o), Error);
    EXPECT_EQ(vis.raysCast(), rays);
}

TEST(Adaptive, MeshSolutionPerPass) {
    const Scene s = builtinScene("cornell");
    const Visibility vis(s);
    AdaptiveOptions o;
    o.maxElements = 500;
    o.maxPasses = 3;
    std::vector<std::uint64_t> passes;
    const MeshSolution sol =
        solveAdaptive(s, vis, o, [&](const MeshSolution& m, std::uint64_t pass) {
            passes.push_back(pass);
            EXPECT_EQ(m.cornerOffset.size(), m.size() + 1);
        });
    EXPECT_EQ(passes.size(), std::size_t(sol.stats["passes"].get<int>()));
    EXPECT_EQ(sol.method, "adaptive");
    EXPECT_LT(sol.vertices.size(), sol.corners.size());  // corners were welded
    EXPECT_EQ(sol.vertexRadiosity.size(), sol.vertices.size());
    const double area = std::accumulate(sol.area.begin(), sol.area.end(), 0.0);
    EXPECT_NEAR(area, totalArea(s), 1e-9 * totalArea(s));
    for (const char* key : {"elements", "form_factors", "rays", "iterations", "residual", "energy",
                            "timings", "parameters", "passes"})
        EXPECT_TRUE(sol.stats.contains(key)) << key;
}
