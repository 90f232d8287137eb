// An iterative solve of a system that gains light every bounce stops with an
// error instead of running out its sweeps: a closed cube of reflectance 0.95
// with one wall twice (as a file included twice at one place gives) has the
// bounce gain rho (0.4 + sqrt(0.56)) = 1.09 (tests/hierarchy/
// test_duplicate_faces.cpp); the cube without the copy converges to the
// furnace's E / (1 - rho).
#include <hrad/core/builtin_scenes.h>
#include <hrad/core/error.h>
#include <hrad/core/visibility.h>
#include <hrad/solvers/form_factor_matrix.h>
#include <hrad/solvers/progressive.h>
#include <hrad/solvers/radiosity_solvers.h>

#include <gtest/gtest.h>

#include <functional>
#include <string>

using namespace hrad;
using namespace hrad::solvers;

namespace {

Scene cube(bool doubledWall) {
    Scene s = furnaceScene(1.0, Color(0.95), Color(1.0 / kPi));
    if (doubledWall) s.patches.push_back(s.patches[2]);
    return s;
}

std::string errorOf(const std::function<void()>& solve) {
    try {
        solve();
    } catch (const Error& e) {
        return e.what();
    }
    return {};
}

struct Matrix {
    explicit Matrix(bool doubledWall)
        : scene(cube(doubledWall)),
          vis(scene),
          mesh(patchMesh(scene)),
          f(assembleFormFactors(scene, vis, mesh)),
          sys(radiositySystem(scene, mesh)) {}
    Scene scene;
    Visibility vis;
    UniformMesh mesh;
    FormFactorMatrix f;
    RadiositySystem sys;
};

SolverOptions options() {
    SolverOptions o;
    o.tolerance = 1e-9;
    o.maxIterations = 1000;
    return o;
}

}  // namespace

TEST(Divergence, JacobiGaussSeidelAndSouthwellStopOnADoubledWall) {
    const Matrix m(true);
    const SolverOptions o = options();
    const std::pair<const char*, std::function<void()>> solves[] = {
        {"Jacobi solve diverges", [&] { solveJacobi(m.f, m.sys, o); }},
        {"Gauss-Seidel solve diverges", [&] { solveGaussSeidel(m.f, m.sys, o); }},
        {"Southwell solve diverges", [&] { solveSouthwell(m.f, m.sys, o); }},
    };
    for (const auto& [what, solve] : solves) {
        const std::string message = errorOf(solve);
        EXPECT_NE(message.find(what), std::string::npos) << message;
        // A wall next to the copies sees both (0.2 each) and four others:
        // a form-factor sum of 1.2, times 0.95.
        EXPECT_NE(message.find("form-factor sum 1.1"), std::string::npos) << message;
    }
}

TEST(Divergence, TheCubeWithoutTheCopyConverges) {
    const Matrix m(false);
    const SolverOptions o = options();
    for (const SolveResult& r :
         {solveJacobi(m.f, m.sys, o), solveGaussSeidel(m.f, m.sys, o), solveSouthwell(m.f, m.sys, o)}) {
        EXPECT_TRUE(r.converged);
        // The furnace, to the row-sum defect of the quadrature.
        for (const Color& b : r.radiosity) EXPECT_NEAR(b.x, 1.0 / (1.0 - 0.95), 0.05 / (1.0 - 0.95));
    }
}

TEST(Divergence, ProgressiveShootingStopsOnADoubledWall) {
    ProgressiveOptions po;
    po.tolerance = 1e-9;
    po.maxShots = 100000;
    {
        const Scene s = cube(true);
        const Visibility vis(s);
        const std::string message = errorOf([&] { shootProgressive(s, vis, patchMesh(s), po); });
        EXPECT_NE(message.find("progressive solve diverges"), std::string::npos) << message;
        EXPECT_NE(message.find("reflectance 0.95"), std::string::npos) << message;
    }
    const Scene s = cube(false);
    const Visibility vis(s);
    const ProgressiveResult r = shootProgressive(s, vis, patchMesh(s), po);
    EXPECT_TRUE(r.converged);
}
