// Vector math and colour aliases over GLM, in double precision throughout
// (geometry and form factors are computed in double; docs/architecture.md).
#pragma once

#include <glm/geometric.hpp>
#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace hrad {

using Vec2 = glm::dvec2;
using Vec3 = glm::dvec3;
/// Linear RGB, three channels everywhere (radiosity, emission, reflectance).
using Color = glm::dvec3;

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kInvPi = 1.0 / kPi;
inline constexpr double kInf = std::numeric_limits<double>::infinity();

inline double cross2(Vec2 a, Vec2 b) {
    return a.x * b.y - a.y * b.x;
}
inline double maxComponent(Color c) {
    return std::max({c.x, c.y, c.z});
}
inline double luminance(Color c) {
    return 0.2126 * c.x + 0.7152 * c.y + 0.0722 * c.z;
}
inline bool isFinite(Vec3 v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}

/// Axis-aligned box; empty until a point is added.
struct Bounds3 {
    Vec3 lo{kInf};
    Vec3 hi{-kInf};

    void extend(Vec3 p) {
        lo = glm::min(lo, p);
        hi = glm::max(hi, p);
    }
    void extend(const Bounds3& b) {
        lo = glm::min(lo, b.lo);
        hi = glm::max(hi, b.hi);
    }
    bool empty() const { return lo.x > hi.x; }
    Vec3 center() const { return 0.5 * (lo + hi); }
    double diagonal() const { return empty() ? 0.0 : glm::length(hi - lo); }
    bool overlaps(const Bounds3& b) const {
        return lo.x <= b.hi.x && b.lo.x <= hi.x && lo.y <= b.hi.y && b.lo.y <= hi.y &&
               lo.z <= b.hi.z && b.lo.z <= hi.z;
    }
};

}  // namespace hrad
