// Hierarchical radiosity in one call (`hrad solve --method hierarchical`):
// Hanrahan, Salzman and Aupperle 1991, with the options of
// hierarchical_options.h; the step-by-step solver is hierarchical_solver.h.
#pragma once

#include <hrad/core/lagrange_vtu.h>
#include <hrad/core/scene.h>
#include <hrad/core/solution.h>
#include <hrad/core/vtk_io.h>
#include <hrad/hierarchy/hierarchical_options.h>

namespace hrad {
class Visibility;
}  // namespace hrad

namespace hrad::hierarchy {

struct HierarchicalResult {
    /// Leaf elements (crack-free: vertices welded within smoothing groups,
    /// i.e. coplanar patches of one material, so vertex radiosity is not
    /// averaged across creases or a light's edge; T-vertices inserted as
    /// extra collinear corners) with radiosity, vertex radiosity, extra cell data
    /// `links_gathered` (links at the leaf or an ancestor) and, when bounds
    /// were solved, `radiosity_lower` and `radiosity_upper`; stats per the
    /// issue (see HierarchicalSolver::stats()).
    MeshSolution solution;
    /// links.vtp: one line per link from receiver centroid to source centroid,
    /// cell data form_factor, transport (B_s F, RGB), receiver_level,
    /// source_level, visibility (0 none, 1 partial, 2 full), receiver_cluster
    /// and source_cluster (1 where that end is a cluster; its level is then
    /// the cluster's depth in the cluster hierarchy).
    PolyData links;
    /// clusters.vtp with clustering (HierarchicalSolver::clustersPolyData),
    /// else empty.
    PolyData clusters;
    /// mesh_ho.vtu with a Galerkin basis (HierarchicalSolver::lagrangeMesh),
    /// else no cells.
    LagrangeMesh highOrder;
    /// The cuts of the trees at depth 0, 1, ... (coarserLagrangeMeshes),
    /// with HierarchicalOptions::coarserCuts; else none.
    std::vector<LagrangeMesh> coarserHighOrder;
};

/// The refine-solve loop to convergence (no link refined in a pass, solve
/// below tolerance) or options.maxPasses. Throws Error on a refused scene
/// (too many initial links or links).
MeshSolution solveHierarchical(const Scene& scene, const Visibility& vis,
                               const HierarchicalOptions& options = {},
                               const HierarchicalPassCallback& onPass = {});
/// The same, also returning the links as PolyData for links.vtp.
HierarchicalResult solveHierarchicalWithLinks(const Scene& scene, const Visibility& vis,
                                              const HierarchicalOptions& options = {},
                                              const HierarchicalPassCallback& onPass = {});

}  // namespace hrad::hierarchy
