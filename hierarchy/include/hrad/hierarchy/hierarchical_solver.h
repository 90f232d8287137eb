// The stateful form of hierarchical radiosity, for repeated refine and solve
// steps, tests and benchmarks; solveHierarchical() is the one-off call.
#pragma once

#include <hrad/core/math.h>
#include <hrad/core/scene.h>
#include <hrad/core/solution.h>
#include <hrad/core/vtk_io.h>
#include <hrad/hierarchy/element_tree.h>
#include <hrad/hierarchy/hierarchical_method.h>
#include <hrad/hierarchy/links.h>

#include <nlohmann/json.hpp>

#include <memory>
#include <span>

namespace hrad {

class Visibility;
struct HierarchyState;

class HierarchicalSolver {
  public:
    /// Checks the options (throws Error on a bad value); no work yet.
    HierarchicalSolver(const Scene& scene, const Visibility& vis, const HierarchicalOptions& opts);
    ~HierarchicalSolver();
    HierarchicalSolver(const HierarchicalSolver&) = delete;
    HierarchicalSolver& operator=(const HierarchicalSolver&) = delete;

    /// Refine and solve alternately (Hanrahan et al. 1991, sec. 4) until a
    /// pass refines no link, or maxPasses; `onPass` sees every pass's leaves.
    void run(const HierarchicalPassCallback& onPass = {});

    /// One refinement pass over all links with the current solution (the
    /// first call creates the initial links between facing, not fully
    /// occluded patches). Returns the number of links that were split.
    std::size_t refine();
    /// Iterate gather / push-pull to the tolerance (and the bounds solve when
    /// enabled). Returns the sweeps of the radiosity solve.
    int solve();

    const ElementTree& elements() const;
    const LinkSet& links() const;
    /// Per element (every level): radiosity, and its bounds if solved.
    std::span<const Color> radiosity() const;
    std::span<const Color> radiosityLower() const;
    std::span<const Color> radiosityUpper() const;
    bool hasBounds() const;
    /// Radiosity of the leaf of `patch` containing surface point `x`.
    Color radiosityAt(int patch, Vec3 x) const;

    /// Leaf mesh with radiosity and the stats below.
    MeshSolution meshSolution() const;
    /// links.vtp content (see HierarchicalResult::links).
    PolyData linksPolyData() const;
    /// Counts, rays, timings, memory, passes, residual, energy balance,
    /// oracle and parameters.
    nlohmann::json stats() const;

  private:
    std::unique_ptr<HierarchyState> s_;
};

}  // namespace hrad
