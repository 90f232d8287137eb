// Internal to hrad::discontinuity: welded scene topology (vertices welded by
// position, edges with their adjacent patches) and a bounding-volume
// geometric helpers for candidate culling (the BVH over patch boxes is
// core/patch_bvh.h).
#pragma once

#include <hrad/core/math.h>
#include <hrad/core/patch_bvh.h>
#include <hrad/core/progress.h>
#include <hrad/core/scene.h>

#include <vector>

namespace hrad::dm {

/// Patch corners welded by position (within `tol`), and the edges between
/// welded corners with the patches on them. Silhouette tests need edge
/// adjacency, which a polygon soup does not have.
struct SceneTopology {
    struct Edge {
        int v0 = -1, v1 = -1;    ///< welded vertex ids, v0 < v1
        std::vector<int> faces;  ///< patches having this edge
    };
    std::vector<Vec3> position;                 ///< welded vertex positions (first occurrence)
    std::vector<std::vector<int>> patchVertex;  ///< per patch, welded id of each corner
    std::vector<std::vector<int>> patchEdge;    ///< per patch, edge id of corner k -> k+1
    std::vector<std::vector<int>> vertexFaces;  ///< per welded vertex, patches touching it
    std::vector<Edge> edges;
};

SceneTopology buildTopology(const Scene& scene, double tol, ProgressReporter& report);

/// Box-plane test: does the plane dot(n, x - p) = 0 (thickened by `tol`) meet the box?
inline bool boxTouchesPlane(const Bounds3& b, Vec3 p, Vec3 n, double tol) {
    const Vec3 c = b.center() - p;
    const Vec3 h = 0.5 * (b.hi - b.lo);
    const double r = std::abs(n.x) * h.x + std::abs(n.y) * h.y + std::abs(n.z) * h.z;
    return std::abs(glm::dot(n, c)) <= r + tol;
}

/// Clip the segment a + t (b - a), t in [t0, t1], to the half-plane
/// f(x) >= 0 where f is affine, given by its values fa = f(a), fb = f(b).
/// Returns false if nothing remains.
inline bool clipParam(double fa, double fb, double& t0, double& t1) {
    if (fa >= 0 && fb >= 0) return t0 <= t1;
    if (fa < 0 && fb < 0) return false;
    const double t = fa / (fa - fb);
    if (fa < 0)
        t0 = std::max(t0, t);
    else
        t1 = std::min(t1, t);
    return t0 <= t1;
}

/// Clip the 2D segment (a, b) to a convex counter-clockwise polygon. End points
/// within `tol` outside an edge count as on it (and stay); cuts lie on the
/// polygon's edges. Returns false if nothing remains; otherwise a, b are replaced.
bool clipToConvex2d(const std::vector<Vec2>& poly, Vec2& a, Vec2& b, double tol);

/// Do both points lie within `tol` of the same edge line of the polygon?
bool onPolygonBoundary2d(const std::vector<Vec2>& poly, Vec2 a, Vec2 b, double tol);

}  // namespace hrad::dm
