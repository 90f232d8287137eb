// hrad_convergence: the data of the convergence figure. One uniform mesh and
// one form-factor matrix; the direct (LU) solution of that system is the
// exact answer, and Jacobi, Gauss-Seidel gathering and Southwell shooting
// (Cohen and Wallace 1993, ch. 5) are each stopped after k iterations to
// measure their error against it, their residual and their time.
//
// Output CSV columns: solver, iterations, steps, seconds, residual, l1, l2,
// max (relative errors of luminance, area-weighted, against the direct
// solution).
#include <hrad/core/error.h>
#include <hrad/core/scene_file.h>
#include <hrad/core/uniform_mesh.h>
#include <hrad/core/visibility.h>
#include <hrad/evaluation/error_metrics.h>
#include <hrad/solvers/form_factor_matrix.h>
#include <hrad/solvers/radiosity_solvers.h>

#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <set>
#include <string>
#include <vector>

using namespace hrad;
using namespace hrad::evaluation;
using namespace hrad::solvers;

int main(int argc, char** argv) {
    CLI::App app{
        "Error, residual and time of the iterative radiosity solvers after k iterations, "
        "against the direct solution of the same uniform system (CSV)"};
    std::string scene = "cornell", out;
    int perPatch = 16, maxIterations = 60, shadowRays = 16, repeats = 3;
    std::vector<std::string> solvers = {"jacobi", "gauss-seidel", "southwell"};
    app.add_option("scene", scene, "Built-in scene name, .obj or .toml scene file")
        ->capture_default_str();
    app.add_option("-o,--out", out, "Output CSV")->required();
    app.add_option("--elements-per-patch", perPatch, "Uniform mesh resolution")
        ->check(CLI::Range(1, 1 << 16))
        ->capture_default_str();
    app.add_option("--max-iterations", maxIterations, "Largest iteration count measured")
        ->check(CLI::Range(1, 100000))
        ->capture_default_str();
    app.add_option("--shadow-rays", shadowRays, "Shadow rays per element pair")
        ->check(CLI::Range(0, 1 << 20))
        ->capture_default_str();
    app.add_option("--repeats", repeats,
                   "Runs per measurement; the shortest time is reported (the others are "
                   "slowed by whatever else the machine runs)")
        ->check(CLI::Range(1, 100))
        ->capture_default_str();
    app.add_option("--solvers", solvers, "Solvers to measure")
        ->check(CLI::IsMember({"jacobi", "gauss-seidel", "southwell"}))
        ->capture_default_str();
    CLI11_PARSE(app, argc, argv);

    try {
        const SceneSource src = loadSceneSource(scene);
        const Visibility vis(src.scene);
        UniformMeshOptions mo;
        mo.elementsPerPatch = perPatch;
        const UniformMesh mesh = buildUniformMesh(src.scene, mo);
        FormFactorOptions fo;
        fo.shadowRays = shadowRays;
        const FormFactorMatrix f = assembleFormFactors(src.scene, vis, mesh, fo);
        const RadiositySystem sys = radiositySystem(src.scene, mesh);
        SolverOptions direct;
        direct.kind = SolverKind::Direct;
        direct.directLimit = std::max<std::size_t>(direct.directLimit, mesh.size());
        const SolveResult exact = solveDirect(f, sys, direct);

        // Iteration counts 1..10, then about 8 per decade: every solver is
        // measured at the same counts.
        std::set<int> counts;
        for (int k = 1; k <= std::min(10, maxIterations); ++k) counts.insert(k);
        for (double k = 10; k <= maxIterations; k *= 1.3335) counts.insert(int(k + 0.5));
        counts.insert(maxIterations);

        std::ofstream csv(out);
        if (!csv) throw Error(fmt::format("cannot write {}", out));
        csv << "solver,iterations,steps,seconds,residual,l1,l2,max,elements\n";
        csv.precision(9);
        for (const std::string& name : solvers) {
            for (int k : counts) {
                SolverOptions o;
                o.kind = parseSolverKind(name);
                o.tolerance = 0.0;  // run exactly k iterations
                o.maxIterations = k;
                SolveResult r = solveRadiosity(f, sys, o);
                for (int k = 1; k < repeats; ++k)
                    r.seconds = std::min(r.seconds, solveRadiosity(f, sys, o).seconds);
                const ErrorReport e = relativeErrors(r.radiosity, exact.radiosity, sys.area);
                csv << name << ',' << r.iterations << ',' << r.steps << ',' << r.seconds << ','
                    << r.residual << ',' << e.luminance.l1 << ',' << e.luminance.l2 << ','
                    << e.luminance.max << ',' << mesh.size() << '\n';
            }
        }
        std::printf(
            "hrad_convergence: %zu elements, %zu form factors, direct residual %.3g -> %s\n",
            mesh.size(), f.nonzeros(), exact.residual, out.c_str());
    } catch (const std::exception& e) {
        std::fprintf(stderr, "hrad_convergence: error: %s\n", e.what());
        return 1;
    }
    return 0;
}
