// Geometric defects of an input scene that are legal but usually modelling
// mistakes: coplanar polygons that overlap, and T-junctions (a vertex of one
// polygon inside an edge of another). Both are found in near-linear time
// (planes sorted by offset and a sweep in each plane; a uniform grid of
// vertices walked along each edge) and reported as warnings.
#pragma once

#include <hrad/core/math.h>
#include <hrad/core/scene.h>

#include <cstddef>
#include <string>
#include <vector>

namespace hrad {

/// One occurrence: the two patches involved and a point where it happens.
struct GeometryDefect {
    int patchA = -1;  ///< overlap: either patch; T-junction: the patch owning the vertex
    int patchB = -1;  ///< overlap: the other patch; T-junction: the patch owning the edge
    Vec3 where{0.0};  ///< overlap: a vertex or centroid inside both; T-junction: the vertex
};

struct SceneGeometryReport {
    /// Pairs of patches facing the same way in the same plane whose interiors
    /// overlap (by more than the tolerance across). Back-to-back coplanar
    /// polygons (a two-sided sheet) are legal and not counted.
    std::size_t coplanarOverlaps = 0;
    /// (vertex position, edge) pairs where a vertex of one patch lies inside
    /// an edge of another (within the tolerance, away from the edge's ends).
    std::size_t tJunctions = 0;
    std::vector<GeometryDefect> overlapExamples;    ///< the first few
    std::vector<GeometryDefect> tJunctionExamples;  ///< the first few
};

struct SceneCheckOptions {
    /// Distance tolerance relative to the scene diameter. Default 1e-7.
    double relTolerance = 1e-7;
    /// Examples kept per kind of defect. Default 3.
    int maxExamples = 3;
};

/// Finds coplanar overlaps and T-junctions among the patches of `scene`.
/// Patches split from one input polygon (same file and line) are not checked
/// against each other.
SceneGeometryReport checkSceneGeometry(const Scene& scene, const SceneCheckOptions& options = {});

/// Where a patch came from: "file:line" if known, else "patch N".
std::string patchSource(const Scene& scene, int patch);

/// checkSceneGeometry, with one warning per kind of defect found (count and
/// examples by file:line) logged and appended to scene.warnings.
SceneGeometryReport warnGeometryDefects(Scene& scene, const SceneCheckOptions& options = {});

}  // namespace hrad
