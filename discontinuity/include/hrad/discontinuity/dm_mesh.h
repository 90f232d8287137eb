// The discontinuity mesh: per patch, a constrained Delaunay triangulation of
// the patch polygon with every discontinuity segment as a union of its edges
// (Lischinski, Tampieri and Greenberg 1992, section 4), built with CGAL's
// Constrained_triangulation_plus_2 over an exact-constructions kernel so that
// crossing and touching segments need no tolerance. Shared patch edges and
// contact lines are split at the vertices of both sides, so the mesh has no
// T-vertices. CGAL stays in dm_mesh_cgal.cpp.
#pragma once

#include <hrad/core/math.h>
#include <hrad/core/scene.h>
#include <hrad/discontinuity/discontinuity.h>

#include <array>
#include <cstdint>
#include <vector>

namespace hrad::dm {

struct DisplayMeshOptions {
    /// Delaunay refinement (CGAL::refine_Delaunay_mesh_2) with this bound on
    /// the triangle edge length, relative to the scene diameter; 0 = no
    /// refinement (only the constrained Delaunay triangulation).
    double refineSize = 0.0;
    /// Shape bound B of CGAL's criteria, B = 1 / (4 sin^2 alpha) for the
    /// smallest angle alpha; 0.125 (the CGAL default) is about 20.7 degrees.
    double shapeBound = 0.125;
    /// Faces whose longest edge is below this fraction of the size bound are
    /// not refined for their shape (only with refinement): the refinement then
    /// ends on segments that meet at small angles or nearly touch.
    double shapeFloor = 1.0 / 16.0;
    /// Per patch (indexed by patch id; may be empty or shorter), points in
    /// the patch's frame inserted as vertices after the segments, before
    /// any refinement: hierarchical-dm gives the corners of the hierarchy's
    /// leaves, so that the mesh is as fine as the solution.
    std::vector<std::vector<Vec2>> extraPoints = {};
    /// Split shared edges and contact lines at the other side's vertices.
    bool conforming = true;
    /// Tolerance relative to the scene diameter: snapping end points onto the
    /// patch boundary, welding end points, shortest segment kept.
    double relTolerance = 1e-7;
    /// Refused up front (before any discontinuity or hierarchy work when
    /// called through hierarchical-dm) when estimateRefinedTriangles() is
    /// above this: every display vertex gets a final gather.
    double maxRefinedTriangles = 5e6;
    /// Progress of the triangulation, the conforming pass and the extraction
    /// of the triangles (patches).
    ProgressCallback progress = {};
};

/// Triangles that Delaunay refinement to options.refineSize gives at least:
/// the patches' area over that of an equilateral triangle with edges of the
/// bound (0 without refinement). The Cornell box at 0.03 gives about half
/// its 12,922 triangles, the discontinuities adding the rest.
double estimateRefinedTriangles(const Scene& scene, const DisplayMeshOptions& options);

/// Throws hrad::Error naming the estimate when it is above
/// options.maxRefinedTriangles.
void checkDisplayMeshBudget(const Scene& scene, const DisplayMeshOptions& options);

struct DisplayMeshStats {
    std::int64_t segmentsInserted = 0;
    std::int64_t segmentsSkipped = 0;   ///< outside the patch or shorter than the tolerance
    std::int64_t conformingPoints = 0;  ///< vertices of neighbours inserted for conformity
    std::int64_t featureWelds = 0;   ///< segment ends welded by their feature key (same line hit)
    std::int64_t patchesFailed = 0;  ///< CGAL failed; the patch got its boundary-only mesh
    /// Constraints crossed after rounding to doubles: the patch kept its
    /// constrained triangulation without Delaunay refinement.
    std::int64_t patchesUnrefined = 0;
    std::int64_t vertices = 0;
    std::int64_t triangles = 0;
    double seconds = 0.0;
};

/// Triangles of all patches. Vertices are per patch (a vertex shared by two
/// patches appears once for each, at the same position up to rounding), so
/// per-patch data such as radiosity can live on them.
struct DisplayMesh {
    std::vector<Vec3> vertices;
    std::vector<Vec2> local;                    ///< each vertex in its patch's frame
    std::vector<int> vertexPatch;               ///< patch of each vertex
    std::vector<std::array<int, 3>> triangles;  ///< counter-clockwise about the patch normal
    std::vector<int> trianglePatch;
    /// Patch p owns vertices [patchVertexBegin[p], patchVertexBegin[p+1]) and
    /// triangles [patchTriangleBegin[p], patchTriangleBegin[p+1]).
    std::vector<int> patchVertexBegin{0};
    std::vector<int> patchTriangleBegin{0};
    DisplayMeshStats stats;
};

/// Triangulates every patch of `scene` with its segments from `set` as
/// constraints (`set` may be empty: then the mesh is the patches' own
/// triangulation, refined if asked).
DisplayMesh buildDisplayMesh(const Scene& scene, const DiscontinuitySet& set,
                             const DisplayMeshOptions& options = {});

}  // namespace hrad::dm
