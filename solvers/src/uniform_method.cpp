// The uniform-mesh methods end to end, producing MeshSolutions with stats.
#include <hrad/core/error.h>
#include <hrad/core/peak_memory.h>
#include <hrad/core/phase_timer.h>
#include <hrad/core/uniform_mesh.h>
#include <hrad/core/visibility.h>
#include <hrad/solvers/uniform_method.h>

#include <tbb/task_arena.h>

namespace hrad::solvers {

namespace {

nlohmann::json colorJson(Color c) {
    return nlohmann::json::array({c.x, c.y, c.z});
}

void addCommonStats(nlohmann::json& stats, const Scene& scene, std::size_t elements) {
    stats["elements"] = elements;
    stats["patches"] = scene.patches.size();
    stats["scene_diameter"] = scene.diameter();
    stats["threads"] = tbb::this_task_arena::max_concurrency();
}

}  // namespace

nlohmann::json toJson(const UniformMeshOptions& opts) {
    return fieldsJson(opts);
}

MeshSolution meshSolution(const UniformMesh& mesh, std::span<const Color> radiosity,
                          std::string method) {
    HRAD_ASSERT(radiosity.size() == mesh.size(), "{} values for {} elements", radiosity.size(),
                mesh.size());
    MeshSolution sol;
    sol.method = std::move(method);
    sol.vertices = mesh.vertices;
    sol.cornerOffset = mesh.cornerOffset;
    sol.corners = mesh.corners;
    sol.patch = mesh.patch;
    sol.level.assign(mesh.size(), 0);
    sol.area = mesh.area;
    sol.radiosity.assign(radiosity.begin(), radiosity.end());
    sol.vertexRadiosity = mesh.vertexValues(radiosity);
    return sol;
}

MeshSolution solveUniform(const Scene& scene, const Visibility& vis,
                          const UniformMethodOptions& opts, const ProgressCallback& progress) {
    PhaseTimer timer;
    timer.start("mesh");
    const UniformMesh mesh = buildUniformMesh(scene, opts.mesh);
    const std::size_t n = mesh.size();
    if (opts.solver.kind == SolverKind::Direct && n > opts.solver.directLimit)
        throw Error(fmt::format(
            "the direct solver is limited to {} elements and the mesh has {}: use an iterative "
            "solver (gauss-seidel, jacobi, southwell), fewer elements or a larger max edge",
            opts.solver.directLimit, n));

    FormFactorOptions ffo = opts.formFactors;
    ffo.reservedBytes += solverWorkBytes(opts.solver.kind, n, 0);
    if (opts.solver.kind == SolverKind::Southwell) ffo.extraCopies += 1;
    timer.start("form factors");
    const FormFactorMatrix f = assembleFormFactors(scene, vis, mesh, ffo, progress);
    const RadiositySystem sys = radiositySystem(scene, mesh);

    timer.start("solve");
    const SolveResult res = solveRadiosity(f, sys, opts.solver);
    timer.start("energy balance");
    const EnergyBalance eb = energyBalance(f, sys, res.radiosity);
    timer.stop();

    MeshSolution sol = meshSolution(mesh, res.radiosity, "uniform");
    std::vector<double> rowSum(n);
    for (std::size_t i = 0; i < n; ++i) rowSum[i] = f.rowSum(i);
    sol.extraCellData.push_back(DataArray::scalar("form_factor_row_sum", std::move(rowSum)));

    nlohmann::json& st = sol.stats;
    st["method"] = "uniform";
    addCommonStats(st, scene, n);
    st["form_factor_method"] = toString(opts.formFactors.method);
    st["form_factors"] = f.formFactors;
    st["element_pairs"] = f.pairs;
    st["form_factor_nonzeros"] = f.nonzeros();
    st["matrix_bytes"] = f.bytes();
    st["rays"] = f.rays;
    st["solver"] = toString(opts.solver.kind);
    st["iterations"] = res.iterations;
    st["steps"] = res.steps;
    st["residual"] = res.residual;
    st["converged"] = res.converged;
    st["residual_history"] = res.history;
    st["energy"] = eb.toJson();
    st["timings"] = timer.toJson();
    st["peak_memory_bytes"] = peakMemoryBytes();
    st["parameters"] = {{"mesh", toJson(opts.mesh)},
                        {"form_factors", opts.formFactors.toJson()},
                        {"solver", opts.solver.toJson()}};
    sol.convergence = {.residual = res.residual, .relativeImbalance = eb.relativeImbalance};
    return sol;
}

MeshSolution solveProgressive(const Scene& scene, const Visibility& vis,
                              const ProgressiveMethodOptions& opts,
                              const SnapshotCallback& snapshot, const ProgressCallback& progress) {
    PhaseTimer timer;
    timer.start("mesh");
    const UniformMesh mesh = buildUniformMesh(scene, opts.mesh);
    const RadiositySystem sys = radiositySystem(scene, mesh);
    const bool ambient = opts.shooting.ambient;

    // Displayed radiosity: B + rho * ambient (Cohen et al. 1988).
    auto display = [&](std::span<const Color> b, std::span<const Color> unshot, Color amb,
                       std::uint64_t shots, double unshotFraction) {
        std::vector<Color> shown(b.begin(), b.end());
        if (ambient)
            for (std::size_t i = 0; i < shown.size(); ++i) shown[i] += sys.reflectance[i] * amb;
        MeshSolution sol = meshSolution(mesh, shown, "progressive");
        sol.extraCellData.push_back(
            DataArray::colors("unshot", std::vector<Color>(unshot.begin(), unshot.end())));
        sol.stats["shots"] = shots;
        sol.stats["unshot_fraction"] = unshotFraction;
        return sol;
    };

    ShotCallback onShot;
    if (snapshot)
        onShot = [&](const ShotState& s) {
            snapshot(display(s.radiosity, s.unshot, s.ambient, s.shot, s.unshotFraction), s.shot);
        };
    timer.start("shooting");
    const ProgressiveResult res =
        shootProgressive(scene, vis, mesh, opts.shooting, onShot, progress);
    timer.stop();

    MeshSolution sol =
        display(res.radiosity, res.unshot, res.ambient, res.shots, res.unshotFraction);
    nlohmann::json& st = sol.stats;
    st["method"] = "progressive";
    addCommonStats(st, scene, mesh.size());
    st["form_factors"] = res.formFactors;
    st["rays"] = res.rays;
    st["iterations"] = res.shots;
    st["residual"] = res.unshotFraction;
    st["residual_kind"] = "unshot power fraction";
    st["converged"] = res.converged;
    st["residual_history"] = res.history;
    st["ambient"] = colorJson(res.ambient);
    st["ambient_applied"] = ambient;
    st["energy"] = res.energy.toJson();
    st["timings"] = timer.toJson();
    st["peak_memory_bytes"] = peakMemoryBytes();
    st["parameters"] = {{"mesh", toJson(opts.mesh)}, {"shooting", opts.shooting.toJson()}};
    sol.convergence = {.residual = res.unshotFraction,
                       .unshotFraction = res.unshotFraction,
                       .relativeImbalance = res.energy.relativeImbalance};
    if (snapshot && (opts.shooting.callbackEvery == 0 ||
                     res.shots % opts.shooting.callbackEvery != 0 || res.shots == 0))
        snapshot(sol, res.shots);
    return sol;
}

namespace {

MeshSolution adaptiveSolution(const Scene& scene, const AdaptiveResult& r) {
    MeshSolution sol;
    sol.method = "adaptive";
    const ElementSet& el = r.elements;
    sol.vertices = el.points;
    sol.cornerOffset = el.offset;
    sol.corners.resize(el.points.size());
    for (std::size_t k = 0; k < el.points.size(); ++k) sol.corners[k] = std::uint32_t(k);
    sol.patch = el.patch;
    sol.level = r.level;
    sol.area = el.area;
    sol.radiosity = r.radiosity;
    const std::vector<int> groups = smoothingGroups(scene);
    std::vector<int> vertexGroup(sol.vertices.size());
    for (std::size_t e = 0; e < sol.patch.size(); ++e)
        for (std::uint32_t c = sol.cornerOffset[e]; c < sol.cornerOffset[e + 1]; ++c)
            vertexGroup[sol.corners[c]] = groups[sol.patch[e]];
    sol.weldVertices(1e-9 * scene.diameter(), vertexGroup);
    sol.reconstructVertexRadiosity();
    std::vector<double> coarse(r.coarsePatch.begin(), r.coarsePatch.end());
    sol.extraCellData.push_back(DataArray::scalar("coarse_patch", std::move(coarse)));
    return sol;
}

}  // namespace

MeshSolution solveAdaptive(const Scene& scene, const Visibility& vis, const AdaptiveOptions& opts,
                           const SnapshotCallback& snapshot, const ProgressCallback& progress) {
    PhaseTimer timer;
    PassCallback onPass;
    if (snapshot)
        onPass = [&](int pass, const AdaptiveResult& r) {
            MeshSolution s = adaptiveSolution(scene, r);
            s.stats["pass"] = pass;
            s.stats["elements"] = r.elements.size();
            snapshot(s, std::uint64_t(pass));
        };
    timer.start("adaptive");
    const AdaptiveResult res = solveSubstructured(scene, vis, opts, onPass, progress);
    timer.stop();

    MeshSolution sol = adaptiveSolution(scene, res);
    nlohmann::json& st = sol.stats;
    st["method"] = "adaptive";
    addCommonStats(st, scene, res.elements.size());
    st["coarse_patches"] = res.patches;
    st["passes"] = res.passes;
    st["elements_per_pass"] = res.elementsPerPass;
    st["budget_reached"] = res.budgetReached;
    st["form_factors"] = res.formFactors;
    st["stored_form_factors"] = res.storedFactors;
    st["rays"] = res.rays;
    st["iterations"] = res.iterations;
    st["residual"] = res.residual;
    st["residual_history"] = res.history;
    st["energy"] = res.energy.toJson();
    st["timings"] = timer.toJson();
    st["peak_memory_bytes"] = peakMemoryBytes();
    st["parameters"] = opts.toJson();
    sol.convergence = {.residual = res.residual, .relativeImbalance = res.energy.relativeImbalance};
    return sol;
}

}  // namespace hrad::solvers
