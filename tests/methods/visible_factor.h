// The exact form factor from a floor point to the part of a light above it
// that one occluder does not hide, for the tests of the final gather.
#pragma once

#include <hrad/core/form_factor.h>
#include <hrad/core/polygon.h>
#include <hrad/core/scene.h>

#include <cstddef>
#include <vector>

namespace hrad::testing {

/// A square light (side 1, at height 2, facing down, exitance 1) above a
/// floor (side 4, facing up) with a black square occluder (side 0.8, at
/// height 1, facing up, one-sided but blocking rays either way) between
/// them. Light and occluder reflect nothing and the floor cannot see
/// itself, so the floor's radiosity is exactly rho E F_visible(x).
inline Scene shadowScene() {
    Scene s;
    s.materials.push_back(Material{"floor", Color(0.5), Color(0.0)});
    s.materials.push_back(Material{"light", Color(0.0), Color(1.0 / kPi)});
    s.materials.push_back(Material{"black", Color(0.0), Color(0.0)});
    auto quad = [&](Vec3 o, Vec3 u, Vec3 v, int material) {
        s.addPatch({o, o + u, o + u + v, o + v}, material);
    };
    quad({-2, 0, -2}, {0, 0, 4}, {4, 0, 0}, 0);          // floor, +y
    quad({-0.5, 2, -0.5}, {1, 0, 0}, {0, 0, 1}, 1);      // light, -y
    quad({-0.4, 1, -0.4}, {0, 0, 0.8}, {0.8, 0, 0}, 2);  // occluder, +y
    return s;
}

/// From point x of the floor (normal +y) to the part of convex light polygon
/// `light`, in the plane y = 2, that patch `occ` of s does not hide:
/// Lambert's formula is additive over polygons, so it is F(light) minus
/// F(light clipped to the occluder's projection from x onto the light's
/// plane), both convex.
inline double visibleFactor(const Scene& s, int occ, const std::vector<Vec3>& light, Vec3 x) {
    const Vec3 n(0, 1, 0);
    std::vector<Vec3> shadow;
    for (const Vec3& c : s.patches[occ].vertices) {
        const double t = (2.0 - x.y) / (c.y - x.y);
        shadow.push_back(x + t * (c - x));
    }
    // Clip the light by each edge of the projected occluder; keep the inside
    // of every edge (clipToHalfSpace keeps dot(n, x - p) >= 0).
    std::vector<Vec3> hidden = light;
    const Vec3 centre = polygonCentroid(shadow);
    for (std::size_t i = 0; i < shadow.size() && hidden.size() >= 3; ++i) {
        const Vec3 a = shadow[i], b = shadow[(i + 1) % shadow.size()];
        Vec3 inward = glm::cross(Vec3(0, 1, 0), b - a);
        if (glm::dot(inward, centre - a) < 0) inward = -inward;
        hidden = clipToHalfSpace(hidden, a, inward);
    }
    const double all = pointPolygonFormFactor(x, n, light);
    const double part = hidden.size() >= 3 ? pointPolygonFormFactor(x, n, hidden) : 0.0;
    return all - part;
}

}  // namespace hrad::testing
