// Progressive refinement shooting: furnace, agreement with the direct solve of
// the same factors, energy accounting, the ambient term, callbacks.
#include <hrad/core/builtin_scenes.h>
#include <hrad/core/visibility.h>
#include <hrad/solvers/form_factor_matrix.h>
#include <hrad/solvers/progressive.h>
#include <hrad/solvers/radiosity_solvers.h>
#include <hrad/solvers/uniform_method.h>

#include <gtest/gtest.h>
#include <tbb/global_control.h>

using namespace hrad;
using namespace hrad::solvers;

namespace {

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

UniformMesh meshOf(const Scene& s, int perPatch) {
    UniformMeshOptions o;
    o.elementsPerPatch = perPatch;
    return buildUniformMesh(s, o);
}

}  // namespace

TEST(Progressive, Furnace) {
    // B = E / (1 - rho), up to the row-sum defect d of the factors (bounded as
    // in the gathering test) and the radiosity not yet shot.
    const double rho = 0.5;
    const Scene s = furnaceScene(1.0, Color(rho), Color(1.0 / kPi));
    const Visibility vis(s);
    const UniformMesh mesh = meshOf(s, 4);
    const FormFactorMatrix f = assembleFormFactors(s, vis, mesh);
    double d = 0.0;
    for (std::size_t i = 0; i < f.n; ++i) d = std::max(d, std::abs(f.rowSum(i) - 1.0));
    ProgressiveOptions po;
    po.tolerance = 1e-9;
    const ProgressiveResult r = shootProgressive(s, vis, mesh, po);
    ASSERT_TRUE(r.converged);
    EXPECT_LT(r.unshotFraction, po.tolerance);
    EXPECT_EQ(r.history.size(), r.shots + 1);
    const double lo = 1.0 / (1.0 - rho * (1.0 - d)), hi = 1.0 / (1.0 - rho * (1.0 + d));
    // Missing: (I - rho F)^-1 rho F DeltaB, per element at most
    // rho' / (1 - rho') max DeltaB with rho' = rho (1 + d), and
    // max DeltaB <= unshot fraction * sum A E / min A (E = 1 here).
    double areaSum = 0.0, areaMin = kInf;
    for (double a : mesh.area) {
        areaSum += a;
        areaMin = std::min(areaMin, a);
    }
    const double rho1 = rho * (1.0 + d);
    const double missing = rho1 / (1.0 - rho1) * r.unshotFraction * areaSum / areaMin;
    for (const Color& b : r.radiosity) {
        EXPECT_GE(b.x, lo - missing - 1e-12);
        EXPECT_LE(b.x, hi + 1e-12);
    }
}

TEST(Progressive, AgreesWithTheDirectSolveOfTheSameFactors) {
    // Shooting uses exactly the quadrature matrix's factors (same rule, same
    // shadow-ray seeds), so it converges to the direct solution of that
    // matrix: B* - B = (I - rho F)^-1 rho F DeltaB, at most
    // rho_max / (1 - rho_max) times the unshot fraction in the power norm.
    const Scene s = builtinScene("cornell");
    const Visibility vis(s);
    const UniformMesh mesh = meshOf(s, 4);
    const FormFactorMatrix f = assembleFormFactors(s, vis, mesh);
    const RadiositySystem sys = radiositySystem(s, mesh);
    SolverOptions so;
    so.kind = SolverKind::Direct;
    const SolveResult direct = solveDirect(f, sys, so);
    double rhoMax = 0.0;
    for (const Color& r : sys.reflectance) rhoMax = std::max(rhoMax, maxComponent(r));

    ProgressiveOptions po;
    po.tolerance = 1e-5;
    const ProgressiveResult r = shootProgressive(s, vis, mesh, po);
    ASSERT_TRUE(r.converged);
    EXPECT_GT(r.rays, 0u);
    EXPECT_GT(r.formFactors, 0u);
    const double dist = powerDistance(sys, r.radiosity, direct.radiosity);
    EXPECT_LE(dist, 1.01 * rhoMax / (1.0 - rhoMax) * r.unshotFraction);
    EXPECT_GT(dist, 0.0);
    // Shooting only adds: B never exceeds the converged answer.
    for (std::size_t i = 0; i < mesh.size(); ++i)
        for (int c = 0; c < 3; ++c)
            EXPECT_LE(r.radiosity[i][c], direct.radiosity[i][c] * (1 + 1e-9) + 1e-9);
}

TEST(Progressive, EnergyIsAccountedShotByShot) {
    // Emitted = absorbed + escaped + unshot after every number of shots.
    const Scene s = builtinScene("cornell");
    const Visibility vis(s);
    const UniformMesh mesh = meshOf(s, 4);
    for (std::uint64_t shots : {1, 7, 50}) {
        ProgressiveOptions po;
        po.maxShots = shots;
        po.tolerance = 0.0;
        const ProgressiveResult r = shootProgressive(s, vis, mesh, po);
        EXPECT_EQ(r.shots, shots);
        EXPECT_LT(r.energy.relativeImbalance, 1e-12) << shots;
        EXPECT_GT(r.energy.escaped.x, 0.0);  // the box is open at the front
        double unshot = 0.0, emitted = 0.0;
        for (std::size_t i = 0; i < mesh.size(); ++i) {
            unshot += mesh.area[i] * (r.unshot[i].x + r.unshot[i].y + r.unshot[i].z);
            const Color e = s.exitance(mesh.patch[i]);
            emitted += mesh.area[i] * (e.x + e.y + e.z);
        }
        EXPECT_NEAR(unshot / emitted, r.unshotFraction, 1e-12);
    }
}

TEST(Progressive, AmbientTermImprovesTheEarlyDisplay) {
    // Cohen et al. 1988: after a few shots, B + rho * ambient is closer to the
    // converged radiosity than B alone. In the furnace (row sums 1,
    // reciprocity) the missing power is exactly
    //   sum A (B* - B) = sum_k rho^k sum A DeltaB = rho / (1 - rho) sum A DeltaB,
    // which is what the ambient term adds.
    const double rho = 0.6;
    const Scene s = furnaceScene(1.0, Color(rho), Color(1.0 / kPi));
    const Visibility vis(s);
    const UniformMesh mesh = meshOf(s, 4);
    const RadiositySystem sys = radiositySystem(s, mesh);
    const std::vector<Color> exact(mesh.size(), Color(1.0 / (1.0 - rho)));
    ProgressiveOptions po;
    po.maxShots = 30;
    po.tolerance = 0.0;
    const ProgressiveResult r = shootProgressive(s, vis, mesh, po);
    std::vector<Color> shown = r.radiosity;
    for (std::size_t i = 0; i < shown.size(); ++i) shown[i] += sys.reflectance[i] * r.ambient;
    const double without = powerDistance(sys, r.radiosity, exact);
    const double with = powerDistance(sys, shown, exact);
    EXPECT_GT(without, 0.1);
    EXPECT_LT(with, 0.2 * without);
    double shownPower = 0.0, exactPower = 0.0;
    for (std::size_t i = 0; i < shown.size(); ++i) {
        shownPower += sys.area[i] * shown[i].x;
        exactPower += sys.area[i] * exact[i].x;
    }
    EXPECT_NEAR(shownPower, exactPower, 1e-4 * exactPower);
}

TEST(Progressive, CallbacksEveryKShots) {
    const Scene s = builtinScene("cornell");
    const Visibility vis(s);
    ProgressiveMethodOptions opts;
    opts.mesh.elementsPerPatch = 1;
    opts.shooting.maxShots = 23;
    opts.shooting.tolerance = 0.0;
    opts.shooting.callbackEvery = 5;
    std::vector<std::uint64_t> steps;
    const MeshSolution sol =
        solveProgressive(s, vis, opts, [&](const MeshSolution& snap, std::uint64_t step) {
            EXPECT_EQ(snap.size(), s.patches.size());
            EXPECT_EQ(snap.stats["shots"], step);
            steps.push_back(step);
        });
    EXPECT_EQ(steps, (std::vector<std::uint64_t>{5, 10, 15, 20, 23}));
    EXPECT_EQ(sol.stats["iterations"], 23);
    EXPECT_EQ(sol.method, "progressive");
    ASSERT_EQ(sol.extraCellData.size(), 1u);
    EXPECT_EQ(sol.extraCellData[0].name, "unshot");
}

TEST(Progressive, IdenticalForAnyThreadCount) {
    const Scene s = builtinScene("cornell");
    const Visibility vis(s);
    const UniformMesh mesh = meshOf(s, 4);
    ProgressiveOptions po;
    po.maxShots = 100;
    ProgressiveResult a, b;
    {
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 1);
        a = shootProgressive(s, vis, mesh, po);
    }
    {
        tbb::global_control gc(tbb::global_control::max_allowed_parallelism, 2);
        b = shootProgressive(s, vis, mesh, po);
    }
    EXPECT_EQ(a.radiosity, b.radiosity);
    EXPECT_EQ(a.history, b.history);
    EXPECT_EQ(a.rays, b.rays);
}
