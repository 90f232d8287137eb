// Errors of a solution at reference points: over all points, over
// non-emitting surfaces and near shadow boundaries (discontinuity segments),
// for the element values and the vertex reconstruction.
#pragma once

#include "method_reference.h"

#include <hrad/core/output.h>

#include <cstdint>
#include <string>
#include <vector>

namespace hrad::cli {

/// Reference values at surface points: from a CSV (`hrad reference`) or from a
/// meshed reference solution evaluated at the points.
struct ReferenceInput {
    std::string file;  ///< the CSV, or the specification of a meshed reference
    std::vector<SurfacePoint> points;
    std::vector<Color> values;
    nlohmann::json method;  ///< meshed reference: its spec and cache entry
};

/// Columns x,y,z,nx,ny,nz,B_r,B_g,B_b of `file`.
ReferenceInput referenceFromCsv(const Scene& scene, const std::string& file);

/// A meshed reference at `pointsFile`'s points, or at 16 stratified points
/// per patch (seed 1, as `hrad sample-points`); its vertex reconstruction.
ReferenceInput referenceFromMethod(const Scene& scene, const Visibility& vis,
                                   const std::string& spec, const std::string& pointsFile,
                                   const CacheOptions& cache, int threads);

/// Discontinuity segments of the scene, by order (D0, D1, D2).
struct BoundaryCounts {
    std::int64_t byOrder[3] = {0, 0, 0};
};

/// Distance from each point to the nearest discontinuity segment
/// (computeDiscontinuities with its default options: D0, D1 and D2 of all
/// emitters) on the point's own patch, infinity if there is none.
std::vector<double> boundaryDistances(const Scene& scene, const std::vector<SurfacePoint>& points,
                                      BoundaryCounts* counts = nullptr);

/// reference_error of stats.json: the norms over all points (cell, vertex),
/// over non-emitting surfaces (*_non_emitting) and over the points within
/// `boundaryRel` * diameter of a discontinuity segment (*_near_boundaries;
/// 0: not computed); writes points.csv into `out`.
nlohmann::json compareWithReference(const Scene& scene, const MeshSolution& sol,
                                    const ReferenceInput& in, double boundaryRel, OutputDir& out);

}  // namespace hrad::cli
