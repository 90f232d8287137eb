// The uniform-mesh methods as the CLI calls them: each takes a scene and its
// visibility, runs one method end to end and returns a MeshSolution whose
// `stats` hold counts, rays, iterations, residual, energy balance, phase
// timings and every parameter.
#pragma once

#include <hrad/core/progress.h>
#include <hrad/core/scene.h>
#include <hrad/core/solution.h>
#include <hrad/core/uniform_mesh.h>
#include <hrad/solvers/adaptive.h>
#include <hrad/solvers/form_factor_matrix.h>
#include <hrad/solvers/progressive.h>
#include <hrad/solvers/radiosity_solvers.h>

#include <cstdint>
#include <functional>
#include <span>

namespace hrad {
class Visibility;
}  // namespace hrad

namespace hrad::solvers {

/// A snapshot of a running method, for a .pvd series: `step` is the shot
/// count (progressive) or the pass (adaptive).
using SnapshotCallback = std::function<void(const MeshSolution& snapshot, std::uint64_t step)>;

struct UniformMethodOptions {
    /// Mesh resolution. Default: 16 elements per patch (no edge length).
    UniformMeshOptions mesh;
    /// Form factors. Default: quadrature of order 3, 16 shadow rays per pair,
    /// memory limit 8 GiB.
    FormFactorOptions formFactors;
    /// Solver. Default: Gauss-Seidel to a relative residual of 1e-6, at most
    /// 1000 sweeps; direct refused above 6000 elements.
    SolverOptions solver;
};

/// Uniform mesh, stored form-factor matrix, one of the gathering solvers
/// (method "uniform"). Throws Error (before the expensive work) if the matrix
/// plus the solver's work space exceed the memory limit or the direct solver
/// is asked for more than solver.directLimit elements. Extra cell data:
/// `form_factor_row_sum`.
MeshSolution solveUniform(const Scene& scene, const Visibility& vis,
                          const UniformMethodOptions& opts = {},
                          const ProgressCallback& progress = {});

struct ProgressiveMethodOptions {
    /// Mesh resolution. Default: 16 elements per patch.
    UniformMeshOptions mesh;
    /// Shooting. Default: to 1e-3 unshot power, at most 100000 shots, with
    /// the ambient term, quadrature order 3, 16 shadow rays; a snapshot every
    /// shooting.callbackEvery shots (default 0 = none).
    ProgressiveOptions shooting;
};

/// Progressive refinement shooting on a uniform mesh (method "progressive").
/// The snapshot callback, if given, receives the state every
/// shooting.callbackEvery shots and always the final state. Extra cell data:
/// `unshot` (the unshot radiosity). The solution's radiosity includes the
/// ambient term if shooting.ambient is set.
MeshSolution solveProgressive(const Scene& scene, const Visibility& vis,
                              const ProgressiveMethodOptions& opts = {},
                              const SnapshotCallback& snapshot = {},
                              const ProgressCallback& progress = {});

/// Adaptive subdivision with substructuring (method "adaptive"); the snapshot
/// callback receives the solution after every pass. Extra cell data:
/// `coarse_patch`. The mesh has T-vertices where neighbours differ in depth;
/// vertex radiosity is the area-weighted average of the elements at each
/// welded corner.
MeshSolution solveAdaptive(const Scene& scene, const Visibility& vis,
                           const AdaptiveOptions& opts = {}, const SnapshotCallback& snapshot = {},
                           const ProgressCallback& progress = {});

/// A MeshSolution over the elements of a uniform mesh with the given
/// radiosity (level 0, vertex radiosity area-weighted); stats left empty.
MeshSolution meshSolution(const UniformMesh& mesh, std::span<const Color> radiosity,
                          std::string method);

nlohmann::json toJson(const UniformMeshOptions& opts);

}  // namespace hrad::solvers
