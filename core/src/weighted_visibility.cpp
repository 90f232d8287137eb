#include <hrad/core/weighted_visibility.h>

#include <algorithm>
#include <cmath>

namespace hrad {

double kernelWeightedVisibleFraction(std::span<const SegmentQuery> rays,
                                     std::span<const std::uint8_t> blocked, Vec3 nFrom, Vec3 nTo,
                                     bool twoSidedTo) {
    double seen = 0.0, all = 0.0;
    std::size_t open = 0;
    for (std::size_t i = 0; i < rays.size(); ++i) {
        const Vec3 d = rays[i].to - rays[i].from;
        const double r2 = glm::dot(d, d);
        const double cx = glm::dot(nFrom, d), cy = -glm::dot(nTo, d);
        const double w = std::max(cx, 0.0) * (twoSidedTo ? std::abs(cy) : std::max(cy, 0.0)) /
                         std::max(r2 * r2, 1e-300);
        all += w;
        if (!blocked[i]) {
            seen += w;
            ++open;
        }
    }
    if (all > 0.0) return seen / all;
    return rays.empty() ? 0.0 : double(open) / double(rays.size());
}

}  // namespace hrad
