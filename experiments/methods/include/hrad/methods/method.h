// The methods of `hrad solve --method NAME`, by name: a registry in the
// manner of pbrt-v4's Integrator::Create. A method maps the declared method
// options (method_options.h) onto its library's options struct, runs the
// library's one-shot solve and hands back what is written out. A new method
// is one file defining its MethodRunner plus one line in registry.cpp's
// table.
#pragma once

#include <hrad/core/lagrange_vtu.h>
#include <hrad/core/progress.h>
#include <hrad/core/solution.h>
#include <hrad/core/vtk_io.h>
#include <hrad/methods/method_options.h>

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace hrad {
class Scene;
class Visibility;
}  // namespace hrad

namespace hrad::methods {

/// The one observer of a running method: the solution every
/// MethodOptions::snapshotEvery steps, with the step (the shot count of
/// progressive, the pass of adaptive and the hierarchical methods). The same
/// type as hrad::solvers::SnapshotCallback of solvers/uniform_method.h.
using Snapshot = std::function<void(const MeshSolution& snapshot, std::uint64_t step)>;

/// What a method hands back to be written out.
struct MethodResult {
    MeshSolution solution;          ///< mesh.vtp
    std::optional<PolyData> links;  ///< links.vtp, for the hierarchical methods
    /// The mesh that images and errors are taken from when it is not
    /// `solution` (hierarchical-dm: the display mesh, dm_mesh.vtp).
    std::optional<MeshSolution> display;
    /// Further files of the method (discontinuities.vtp), by file name.
    std::vector<std::pair<std::string, PolyData>> extraFiles;
    /// mesh_ho.vtu: the solution as higher-order Lagrange cells, for a
    /// method with a polynomial basis.
    std::optional<LagrangeMesh> highOrder;
    /// The same field on coarser cuts of the element trees (depth 0, 1, ...),
    /// the higher-order candidates of `--display auto` besides mesh_ho.vtu's.
    std::vector<LagrangeMesh> coarserHighOrder;

    MeshSolution& evaluated() { return display ? *display : solution; }
    const MeshSolution& evaluated() const { return display ? *display : solution; }
};

/// One method: the library call behind `--method NAME`, with the options
/// mapped onto the library's. `snapshot`, when set, sees the solution every
/// o.snapshotEvery steps (shots or passes).
using MethodRunner = MethodResult (*)(const MethodOptions& o, const Scene& scene,
                                      const Visibility& vis, const Snapshot& snapshot,
                                      const ProgressCallback& progress);
struct Method {
    std::string name;  ///< the --method name
    MethodRunner run;
};

/// Every method, in the order --help lists them (registry.cpp).
const std::vector<Method>& registeredMethods();
/// The method called `name`, or nullptr.
const Method* findMethod(const std::string& name);

/// Run one method end to end by its name o.method. Throws Error for an
/// unknown name, naming the methods and the closest one.
MethodResult runMethod(const MethodOptions& o, const Scene& scene, const Visibility& vis,
                       const Snapshot& snapshot = {}, const ProgressCallback& progress = {});

}  // namespace hrad::methods
