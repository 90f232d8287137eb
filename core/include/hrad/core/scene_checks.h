// Geometric defects of an input scene that are legal but usually modelling
// mistakes: coincident duplicate polygons (the same face twice), coplanar
// polygons that overlap, and T-junctions (a vertex of one polygon inside an
// edge of another). All are found in near-linear time (a grid of centroids;
// planes sorted by offset and a sweep in each plane; a uniform grid of
// vertices walked along each edge). Duplicates are removed on loading
// (removeCoincidentDuplicates), the others reported as warnings.
#pragma once

#include <hrad/core/math.h>
#include <hrad/core/scene.h>

#include <cstddef>
#include <utility>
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
    /// Patches whose vertex loop equals an earlier patch's (same vertices
    /// within the tolerance, same order and so the same facing), whatever
    /// their source: the same surface twice, e.g. a file included twice at
    /// the same place. Not counted again among the overlaps.
    std::size_t coincidentDuplicates = 0;
    std::vector<GeometryDefect> duplicateExamples;  ///< the first few: earlier patch, duplicate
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

/// For each patch that coincides with an earlier one (see
/// SceneGeometryReport::coincidentDuplicates), the pair (first such earlier
/// patch, the duplicate), sorted by the duplicate. `relTolerance` is relative
/// to the scene diameter.
std::vector<std::pair<int, int>> findCoincidentDuplicates(const Scene& scene,
                                                          double relTolerance = 1e-7);

/// Removes every patch that coincides with an earlier one, keeping the first
/// of each set, with one warning (count, examples by file:line, how many of
/// them differ in material). Two coincident faces facing the same way are one
/// surface solved twice: each receives and reflects the light the other
/// receives, so the pair reflects it twice and a solve can gain energy
/// without bound. Called by validateScene before any other check; patches
/// must not have twins yet. Returns the number removed.
std::size_t removeCoincidentDuplicates(Scene& scene, const SceneCheckOptions& options = {});

/// Every pair of patches (lower index first, sorted) that
/// SceneGeometryReport::coplanarOverlaps counts. `relTolerance` is relative
/// to the scene diameter.
std::vector<std::pair<int, int>> findCoplanarOverlaps(const Scene& scene,
                                                      double relTolerance = 1e-7);

/// Cuts the overlap of every pair of coplanar patches facing the same way
/// (findCoplanarOverlaps) out of one of the two, so that each part of the
/// surface is one patch: two polygons in one place are one surface solved
/// twice, which reflects the light of the overlap twice. A receiver's
/// shadow ray ends just short of the source's plane and so never meets the
/// coplanar twin, so each counts the overlap's solid angle: between two
/// interpenetrating copies of a box facing inward (the Graz office's
/// shelves), a face's form-factor sum reaches 1.8 and the solve diverges.
/// The overlap stays with the patch that emits, else the smaller (a poster
/// on a wall, a light panel flush in a ceiling), else the earlier; the
/// other is replaced by the convex pieces of its difference (same material,
/// source line and group), or removed if nothing of it is left. One warning
/// (pairs, patches cut, pieces, patches removed, examples by file:line).
/// Called by validateScene after removeCoincidentDuplicates, before patches
/// have twins. Returns the number of pairs.
std::size_t cutCoplanarOverlaps(Scene& scene, const SceneCheckOptions& options = {});

/// Finds coincident duplicates, coplanar overlaps and T-junctions among the patches of `scene`.
/// Patches split from one input polygon (same file and line) are not checked
/// against each other.
SceneGeometryReport checkSceneGeometry(const Scene& scene, const SceneCheckOptions& options = {});

/// Where a patch came from: "file:line" if known, with the include chain of
/// its instance for a face of an included file ("x.mgf:12, included from
/// y.mgf:3"), else "patch N".
std::string patchSource(const Scene& scene, int patch);

/// checkSceneGeometry, with one warning per kind of defect found (count and
/// examples by file:line) logged and appended to scene.warnings.
SceneGeometryReport warnGeometryDefects(Scene& scene, const SceneCheckOptions& options = {});

}  // namespace hrad
