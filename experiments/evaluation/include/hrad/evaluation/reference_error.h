// Errors of a solution at reference points: over all points, over
// non-emitting surfaces and near shadow boundaries (discontinuity segments),
// for the element values and the vertex reconstruction.
#pragma once

#include <hrad/core/lagrange_vtu.h>
#include <hrad/core/output_dir.h>
#include <hrad/evaluation/reference_points.h>

#include <cstdint>
#include <vector>

namespace hrad::evaluation {

/// Discontinuity segments of the scene, by order (D0, D1, D2).
struct BoundaryCounts {
    std::int64_t byOrder[3] = {0, 0, 0};
};

/// Distance from each point to the nearest discontinuity segment
/// (computeDiscontinuities with its default options: D0, D1 and D2 of all
/// emitters) on the point's own patch, infinity if there is none.
std::vector<double> boundaryDistances(const Scene& scene,
                                      const std::vector<solvers::SurfacePoint>& points,
                                      BoundaryCounts* counts = nullptr);

/// reference_error of stats.json: the norms over all points (cell, vertex),
/// over non-emitting surfaces (*_non_emitting) and over the points within
/// `boundaryRel` * diameter of a discontinuity segment (*_near_boundaries;
/// 0: not computed); writes points.csv into `out`. With `basis` (a
/// polynomial basis's leaves, mesh_ho.vtu) also the error of the basis's own
/// field (basis, basis_non_emitting, basis_near_boundaries): each point's
/// value is the polynomial of the cell that holds it, not the vertex
/// average, and points.csv gains basis_r, basis_g, basis_b. A norm that is
/// undefined (no points, or a reference that is zero wherever it is
/// compared) is null and logged as a warning.
nlohmann::json compareWithReference(const Scene& scene, const MeshSolution& sol,
                                    const ReferenceInput& in, double boundaryRel, OutputDir& out,
                                    const LagrangeMesh* basis = nullptr);

/// The field of `basis`'s cells at `points` (each point's patch frame
/// coordinates into the cell holding it, or the nearest one; zero on a patch
/// without cells).
std::vector<Color> basisFieldAt(const Scene& scene, const LagrangeMesh& basis,
                                const std::vector<solvers::SurfacePoint>& points);

}  // namespace hrad::evaluation
