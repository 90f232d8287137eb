// The gathering solvers against exact answers (furnace), against each other
// (direct solve on a Cornell mesh), and the energy balance of their solutions.
#include <hrad/core/builtin_scenes.h>
#include <hrad/core/error.h>
#include <hrad/core/visibility.h>
#include <hrad/solvers/form_factor_matrix.h>
#include <hrad/solvers/radiosity_solvers.h>
#include <hrad/solvers/uniform_method.h>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <memory>

using namespace hrad;
using namespace hrad::solvers;

namespace {

constexpr SolverKind kAllSolvers[] = {SolverKind::Direct, SolverKind::Jacobi,
                                      SolverKind::GaussSeidel, SolverKind::Southwell};

/// sum_i A_i sum_c |a_ic - b_ic| / sum_i A_i sum_c E_ic: the norm in which the
/// solvers' residuals are measured.
double powerDistance(const RadiositySystem& sys, std::span<const Color> a,
                     std::span<const Color> b) {
    double d = 0.0, e = 0.0;
    for (std::size_t i = 0; i < sys.size(); ++i) {
        const Color x = glm::abs(a[i] - b[i]);
        d += sys.area[i] * (x.x + x.y + x.z);
        e += sys.area[i] * (sys.emission[i].x + sys.emission[i].y + sys.emission[i].z);
    }
    return d / e;
}

double maxReflectance(const RadiositySystem& sys) {
    double m = 0.0;
    for (const Color& r : sys.reflectance) m = std::max(m, maxComponent(r));
    return m;
}

/// A small Cornell mesh (194 elements) and its quadrature matrix, shared by
/// the tests of this file.
struct Cornell {
    Scene scene = builtinScene("cornell");
    std::unique_ptr<Visibility> vis = std::make_unique<Visibility>(scene);
    UniformMesh mesh;
    FormFactorMatrix f;
    RadiositySystem sys;
    SolveResult direct;
    Cornell() {
        UniformMeshOptions o;
        o.elementsPerPatch = 9;
        mesh = buildUniformMesh(scene, o);
        f = assembleFormFactors(scene, *vis, mesh);
        sys = radiositySystem(scene, mesh);
        SolverOptions so;
        so.kind = SolverKind::Direct;
        direct = solveDirect(f, sys, so);
    }
};
const Cornell& cornell() {
    static const Cornell c;
    return c;
}

}  // namespace

TEST(RadiositySolvers, FurnaceEverySolver) {
    // Closed cube, E and rho the same everywhere: B = E / (1 - rho). With row
    // sums s_i in [1 - d, 1 + d] the discrete answer lies between
    // E / (1 - rho (1 - d)) and E / (1 - rho (1 + d)) (the inverse is monotone).
    const double rho = 0.5;
    const Scene s = furnaceScene(1.0, Color(rho), Color(1.0 / kPi));
    const Visibility vis(s);
    UniformMeshOptions mo;
    mo.elementsPerPatch = 4;
    const UniformMesh mesh = buildUniformMesh(s, mo);
    const FormFactorMatrix f = assembleFormFactors(s, vis, mesh);
    const RadiositySystem sys = radiositySystem(s, mesh);
    double d = 0.0;
    for (std::size_t i = 0; i < f.n; ++i) d = std::max(d, std::abs(f.rowSum(i) - 1.0));
    const double lo = 1.0 / (1.0 - rho * (1.0 - d)), hi = 1.0 / (1.0 - rho * (1.0 + d));
    for (SolverKind k : kAllSolvers) {
        SolverOptions so;
        so.kind = k;
        so.tolerance = 1e-10;
        const SolveResult r = solveRadiosity(f, sys, so);
        EXPECT_TRUE(r.converged) << toString(k);
        EXPECT_LT(r.residual, so.tolerance) << toString(k);
        EXPECT_EQ(r.history.size(),
                  k == SolverKind::Southwell ? r.history.size() : std::size_t(r.iterations) + 1);
        for (const Color& b : r.radiosity)
            for (int c = 0; c < 3; ++c) {
                EXPECT_GE(b[c], lo - 1e-8) << toString(k);
                EXPECT_LE(b[c], hi + 1e-8) << toString(k);
            }
    }
}

TEST(RadiositySolvers, AgreeWithDirectOnCornell) {
    // B - B* = (I - rho F)^-1 r, and in the power norm |(I - rho F)^-1| <=
    // 1 / (1 - rho_max) when F is reciprocal with row sums <= 1 (to the
    // quadrature tolerance here).
    const Cornell& c = cornell();
    ASSERT_LT(c.direct.residual, 1e-12);
    const double bound = 1.0 / (1.0 - maxReflectance(c.sys));
    for (SolverKind k : {SolverKind::Jacobi, SolverKind::GaussSeidel, SolverKind::Southwell}) {
        SolverOptions so;
        so.kind = k;
        so.tolerance = 1e-9;
        const SolveResult r = solveRadiosity(c.f, c.sys, so);
        ASSERT_TRUE(r.converged) << toString(k);
        EXPECT_LE(powerDistance(c.sys, r.radiosity, c.direct.radiosity), 1.01 * bound * r.residual)
            << toString(k);
    }
}

TEST(RadiositySolvers, GaussSeidelNeedsFewerSweepsThanJacobi) {
    const Cornell& c = cornell();
    SolverOptions so;
    so.tolerance = 1e-8;
    so.kind = SolverKind::Jacobi;
    const SolveResult jacobi = solveRadiosity(c.f, c.sys, so);
    so.kind = SolverKind::GaussSeidel;
    const SolveResult gs = solveRadiosity(c.f, c.sys, so);
    ASSERT_TRUE(jacobi.converged && gs.converged);
    EXPECT_LT(gs.iterations, jacobi.iterations);
    // One Jacobi step contracts the residual by rho_max in the power norm
    // (reciprocity and row sums hold to the quadrature tolerance).
    const double rhoMax = maxReflectance(c.sys);
    for (std::size_t k = 1; k < jacobi.history.size(); ++k)
        EXPECT_LE(jacobi.history[k], rhoMax * (1.0 + 1e-2) * jacobi.history[k - 1]) << k;
}

TEST(RadiositySolvers, EnergyBalanceInAClosedBox) {
    // A closed box lit by its floor only, coloured walls: everything emitted
    // is absorbed. For a converged B (B = E + rho H, H = F B),
    //   absorbed = sum A (1 - rho) H = sum A (1 - rho)/rho (B - E),
    //   emitted - absorbed = sum_j B_j (A_j - sum_i A_i F_ij),
    // the column-sum defect, which reciprocity turns into A_j (1 - row sum j).
    Scene s;
    s.materials.push_back(Material{"lamp", Color(0.3), Color(1.0, 0.9, 0.8)});
    s.materials.push_back(Material{"red", Color(0.7, 0.2, 0.1), Color(0.0)});
    s.materials.push_back(Material{"white", Color(0.6), Color(0.0)});
    const double a = 3.0;
    const Vec3 v[8] = {{0, 0, 0}, {a, 0, 0}, {a, a, 0}, {0, a, 0},
                       {0, 0, a}, {a, 0, a}, {a, a, a}, {0, a, a}};
    const int faces[6][4] = {{0, 1, 2, 3}, {4, 7, 6, 5}, {0, 4, 5, 1},
                             {3, 2, 6, 7}, {0, 3, 7, 4}, {1, 5, 6, 2}};
    for (int k = 0; k < 6; ++k) {
        const auto& fc = faces[k];
        s.addPatch({v[fc[0]], v[fc[1]], v[fc[2]], v[fc[3]]}, k == 0 ? 0 : (k == 4 ? 1 : 2));
    }
    const Visibility vis(s);
    UniformMeshOptions mo;
    mo.elementsPerPatch = 9;
    const UniformMesh mesh = buildUniformMesh(s, mo);
    const FormFactorMatrix f = assembleFormFactors(s, vis, mesh);
    const RadiositySystem sys = radiositySystem(s, mesh);
    SolverOptions so;
    so.tolerance = 1e-12;
    const SolveResult r = solveGaussSeidel(f, sys, so);
    ASSERT_TRUE(r.converged);
    const EnergyBalance eb = energyBalance(f, sys, r.radiosity);

    double colDefect = 0.0, rowDefect = 0.0;
    const FormFactorMatrix t = transposed(f);
    Color leaving(0.0), absorbedFromB(0.0);
    for (std::size_t j = 0; j < f.n; ++j) {
        double col = 0.0;
        for (std::uint64_t k = t.rowOffset[j]; k < t.rowOffset[j + 1]; ++k)
            col += sys.area[t.column[k]] * t.value[k];
        colDefect = std::max(colDefect, std::abs(1.0 - col / sys.area[j]));
        rowDefect = std::max(rowDefect, std::abs(1.0 - f.rowSum(j)));
        leaving += sys.area[j] * r.radiosity[j];
        absorbedFromB += sys.area[j] * (Color(1.0) - sys.reflectance[j]) / sys.reflectance[j] *
                         (r.radiosity[j] - sys.emission[j]);
    }
    for (int c = 0; c < 3; ++c) {
        const double slack = 2.0 * so.tolerance * (eb.emitted.x + eb.emitted.y + eb.emitted.z);
        EXPECT_NEAR(eb.absorbed[c], eb.emitted[c], colDefect * leaving[c] + slack) << c;
        EXPECT_LE(std::abs(eb.escaped[c]), rowDefect * leaving[c] + slack) << c;
        EXPECT_NEAR(absorbedFromB[c], eb.absorbed[c], 1e-9 * eb.emitted[c]) << c;
    }
    EXPECT_LT(eb.relativeImbalance, colDefect * maxComponent(leaving / eb.emitted) + 1e-9);
}

TEST(RadiositySolvers, DirectSolverRefusesLargeSystems) {
    const Cornell& c = cornell();
    SolverOptions so;
    so.kind = SolverKind::Direct;
    so.directLimit = 100;
    EXPECT_THROW(solveRadiosity(c.f, c.sys, so), Error);
    UniformMethodOptions uo;
    uo.mesh.elementsPerPatch = 9;
    uo.solver = so;
    const std::uint64_t rays = c.vis->raysCast();
    EXPECT_THROW(solveUniform(c.scene, *c.vis, uo), Error);
    EXPECT_EQ(c.vis->raysCast(), rays) << "refused only after computing form factors";
}

TEST(RadiositySolvers, IdenticalForAnyThreadCount) {
    const Cornell& c = cornell();
    UniformMethodOptions uo;
    uo.mesh.elementsPerPatch = 4;
    for (SolverKind k : {SolverKind::Jacobi, SolverKind::GaussSeidel, SolverKind::Southwell}) {
        uo.solver.kind = k;
        MeshSolution a, b;
        {
            tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 1);
            a = solveUniform(c.scene, *c.vis, uo);
        }
        {
            tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 2);
            b = solveUniform(c.scene, *c.vis, uo);
        }
        ASSERT_EQ(a.radiosity.size(), b.radiosity.size());
        for (std::size_t e = 0; e < a.radiosity.size(); ++e)
            ASSERT_EQ(a.radiosity[e], b.radiosity[e]) << toString(k) << " element " << e;
        EXPECT_EQ(a.stats["iterations"], b.stats["iterations"]);
    }
}

TEST(RadiositySolvers, NamesRoundTrip) {
    for (SolverKind k : kAllSolvers) EXPECT_EQ(parseSolverKind(toString(k)), k);
    EXPECT_THROW(parseSolverKind("conjugate-gradient"), Error);
}
