// Reference values at surface points, and a solution's values at the same
// points: what every reference error is computed from.
#pragma once

#include <hrad/core/solution.h>
#include <hrad/evaluation/csv.h>
#include <hrad/solvers/path_reference.h>

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace hrad::evaluation {

/// The points of a CSV with columns x,y,z,nx,ny,nz, each located on its
/// patch; an InputError naming the file and line for a point on no patch.
std::vector<solvers::SurfacePoint> readSurfacePoints(const Csv& csv, const std::string& file,
                                                     const Scene& scene);

/// A solution's values at surface points: element value and vertex reconstruction.
struct PointValues {
    std::vector<Color> cell, vertex;
};
PointValues evaluateAt(const Scene& scene, const MeshSolution& sol,
                       const std::vector<solvers::SurfacePoint>& points);

/// Reference values at surface points: from a CSV (`hrad reference`) or from a
/// meshed reference solution evaluated at the points.
struct ReferenceInput {
    std::string file;  ///< the CSV, or the specification of a meshed reference
    std::vector<solvers::SurfacePoint> points;
    std::vector<Color> values;
    nlohmann::json method;  ///< meshed reference: its spec and cache entry
};

/// Columns x,y,z,nx,ny,nz,B_r,B_g,B_b of `file`; an InputError if it has no
/// rows (a norm over no points is undefined).
ReferenceInput referenceFromCsv(const Scene& scene, const std::string& file);

}  // namespace hrad::evaluation
