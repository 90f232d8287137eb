#include <hrad/core/weighted_visibility.h>

#include <algorithm>
#include <cmath>

namespace hrad {

namespace {

/// cos_x cos_y / r^2 of a ray's end points, without the 1 / pi.
double pairKernel(const SegmentQuery& ray, Vec3 nFrom, Vec3 nTo, bool twoSidedTo) {
    const Vec3 d = ray.to - ray.from;
    const double r2 = glm::dot(d, d);
    const double cx = glm::dot(nFrom, d), cy = -glm::dot(nTo, d);
    return std::max(cx, 0.0) * (twoSidedTo ? std::abs(cy) : std::max(cy, 0.0)) /
           std::max(r2 * r2, 1e-300);
}

}  // namespace

double kernelWeightedVisibleFraction(std::span<const SegmentQuery> rays,
                                     std::span<const std::uint8_t> blocked, Vec3 nFrom, Vec3 nTo,
                                     bool twoSidedTo) {
    double seen = 0.0, all = 0.0;
    std::size_t open = 0;
    for (std::size_t i = 0; i < rays.size(); ++i) {
        const double w = pairKernel(rays[i], nFrom, nTo, twoSidedTo);
        all += w;
        if (!blocked[i]) {
            seen += w;
            ++open;
        }
    }
    if (all > 0.0) return seen / all;
    return rays.empty() ? 0.0 : double(open) / double(rays.size());
}

double visibleFractionByDifference(std::span<const SegmentQuery> rays,
                                   std::span<const std::uint8_t> blocked, Vec3 nFrom, Vec3 nTo,
                                   double toArea, double unoccluded, bool twoSidedTo) {
    if (!(unoccluded > 0.0) || rays.empty())
        return kernelWeightedVisibleFraction(rays, blocked, nFrom, nTo, twoSidedTo);
    double hidden = 0.0;
    for (std::size_t i = 0; i < rays.size(); ++i)
        if (blocked[i]) hidden += pairKernel(rays[i], nFrom, nTo, twoSidedTo);
    const double occluded = toArea * hidden / (kPi * double(rays.size()));
    return std::clamp(1.0 - occluded / unoccluded, 0.0, 1.0);
}

}  // namespace hrad
