// Shaft culling (Haines and Wallace 1994): a convex volume that contains
// every segment between two elements; a patch that does not enter it cannot
// block any of them. Our shaft is the exact convex hull of the two convex
// polygons (tighter than Haines and Wallace's hull of the two boxes), found
// from its candidate faces: each polygon's plane and every plane through an
// edge of one polygon and a vertex of the other. PatchBvh::mayBlock
// (core/patch_bvh.h) finds the patches that may enter a shaft.
#pragma once

#include <hrad/core/math.h>
#include <hrad/core/patch_bvh.h>
#include <hrad/core/scene.h>

#include <span>
#include <vector>

namespace hrad::hierarchy {

struct Shaft {
    struct Plane {
        Vec3 n;    ///< unit outward normal
        double d;  ///< inside: dot(n, x) <= d
    };
    std::vector<Plane> planes;
    Bounds3 box;

    /// True if convex polygon `poly` lies entirely outside (or on the surface
    /// of) the shaft, by a plane that separates it: it cannot block.
    bool separates(std::span<const Vec3> poly, double tol) const;
    /// True if the box lies entirely outside one plane or outside `box`.
    bool separates(const Bounds3& b, double tol) const;
};

/// The convex hull of two convex polygons as a set of supporting planes.
/// `tol` is the length below which a point counts as on a plane.
void buildShaft(std::span<const Vec3> a, std::span<const Vec3> b, double tol, Shaft& out);

}  // namespace hrad::hierarchy
