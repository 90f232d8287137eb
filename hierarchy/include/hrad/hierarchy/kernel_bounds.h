// Conservative bounds of the unoccluded point-to-element form factor over a
// receiver element (Lischinski, Smits and Greenberg 1994, sec. 4.1). With
// h_r(y) the height of a source point above the receiver's plane and h_s(x)
// that of a receiver point above the source's plane, the kernel is exactly
//   cos_r cos_s / (pi d^2) = h_r(y) h_s(x) / (pi d^4),
// and heights are linear, so their extremes over convex polygons are at
// vertices; d lies between the polygons' distance and their largest vertex
// distance. Then for every receiver point x
//   A_s h_r,lo h_s,lo / (pi d_max^4) <= F(x) <= min(1, A_s K_max),
//   K_max = min(1, h_r,hi / d_min) min(1, h_s,hi / d_min) / (pi d_min^2).
#pragma once

#include <hrad/core/math.h>

#include <span>

namespace hrad::hierarchy {

/// Smallest distance between two convex planar polygons (0 if they touch or
/// cross); `na`, `nb` are their unit normals.
double convexPolygonDistance(std::span<const Vec3> a, Vec3 na, std::span<const Vec3> b, Vec3 nb);

/// Largest distance between a vertex of `a` and a vertex of `b` (the largest
/// distance between the polygons).
double maxVertexDistance(std::span<const Vec3> a, std::span<const Vec3> b);

struct FormFactorRange {
    double lo = 0.0, hi = 0.0;
};

/// Conservative range of F(x) = int_s cos cos / (pi d^2) over receiver points
/// x, without occlusion. `nr` is the receiver's unit normal (its receiving
/// side), `ns` the source's unit emitting normal, `areaS` its area.
FormFactorRange conservativeFormFactorRange(std::span<const Vec3> receiver, Vec3 nr,
                                            std::span<const Vec3> source, Vec3 ns, double areaS);

}  // namespace hrad::hierarchy
