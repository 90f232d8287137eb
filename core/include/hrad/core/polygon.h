// Planar polygons and their local 2D frames.
#pragma once

#include <hrad/core/math.h>

#include <array>
#include <optional>
#include <span>
#include <utility>
#include <vector>

namespace hrad {

/// Orthonormal frame of a plane: origin, in-plane axes u and v, normal n = u x v.
struct Frame {
    Vec3 origin{0.0};
    Vec3 u{1, 0, 0}, v{0, 1, 0}, n{0, 0, 1};

    /// Frame with normal n at origin o; u follows the polygon's first edge if given.
    static Frame fromNormal(Vec3 o, Vec3 n, Vec3 uHint = Vec3(0.0));

    Vec2 toLocal(Vec3 p) const {
        const Vec3 d = p - origin;
        return {glm::dot(d, u), glm::dot(d, v)};
    }
    Vec3 toWorld(Vec2 q) const { return origin + q.x * u + q.y * v; }
    double height(Vec3 p) const { return glm::dot(p - origin, n); }
};

/// Newell's normal: its length is twice the polygon's (vector) area, its
/// direction follows the right-hand rule of the vertex order. Robust for
/// slightly non-planar and concave polygons.
Vec3 newellNormal(std::span<const Vec3> poly);
double polygonArea(std::span<const Vec3> poly);
/// Area-weighted centroid of a planar polygon.
Vec3 polygonCentroid(std::span<const Vec3> poly);
/// Largest distance between two vertices.
double polygonDiameter(std::span<const Vec3> poly);
/// Largest distance of a vertex from the plane through the centroid with the
/// Newell normal.
double planarityDeviation(std::span<const Vec3> poly);

double signedArea2d(std::span<const Vec2> poly);
bool isConvex2d(std::span<const Vec2> poly);
/// A pair of edges (edge i runs from vertex i to i + 1) that cross, touch or
/// fold back on each other, or {0, 0} for a polygon that winds around more
/// than once; nothing for a simple polygon. Quadratic in the vertex count
/// for a concave polygon, linear for a convex one.
std::optional<std::pair<int, int>> selfIntersection2d(std::span<const Vec2> poly);
bool pointInConvex2d(std::span<const Vec2> poly, Vec2 p, double eps = 0.0);
/// Ear-clipping triangulation of a simple polygon (either orientation).
/// Returns triangles as vertex-index triples in the input's orientation.
std::vector<std::array<int, 3>> triangulate2d(std::span<const Vec2> poly);

/// Clip a polygon to the half-space dot(n, x - p) >= 0 (Sutherland-Hodgman).
std::vector<Vec3> clipToHalfSpace(std::span<const Vec3> poly, Vec3 p, Vec3 n);

}  // namespace hrad
