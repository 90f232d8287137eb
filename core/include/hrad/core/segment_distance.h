// The point of a segment closest to a point, in 2D or 3D: one definition for
// every distance-to-edge and distance-to-discontinuity test.
#pragma once

#include <glm/geometric.hpp>

#include <algorithm>

namespace hrad {

/// Parameter t of the foot of the perpendicular from x onto the line a + t (b - a),
/// unclamped; 0 for a degenerate segment (a == b).
template <class V>
double segmentParameter(const V& x, const V& a, const V& b) {
    const V e = b - a;
    const double ee = glm::dot(e, e);
    return ee > 0.0 ? glm::dot(x - a, e) / ee : 0.0;
}

/// The point of segment [a, b] closest to x.
template <class V>
V closestPointOnSegment(const V& x, const V& a, const V& b) {
    return a + std::clamp(segmentParameter(x, a, b), 0.0, 1.0) * (b - a);
}

/// Distance from x to segment [a, b], and its square.
template <class V>
double segmentDistance(const V& x, const V& a, const V& b) {
    return glm::length(x - closestPointOnSegment(x, a, b));
}
/// The same, with the parameter of the perpendicular's foot (unclamped) in t.
template <class V>
double segmentDistance(const V& x, const V& a, const V& b, double& t) {
    t = segmentParameter(x, a, b);
    return glm::length(x - (a + std::clamp(t, 0.0, 1.0) * (b - a)));
}
template <class V>
double segmentDistance2(const V& x, const V& a, const V& b) {
    const V d = x - closestPointOnSegment(x, a, b);
    return glm::dot(d, d);
}

}  // namespace hrad
