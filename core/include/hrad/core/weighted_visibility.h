// The visible fraction of a set of shadow rays between two surfaces, each
// ray weighed by the point-pair kernel cos_x cos_y / r^2 of its end points.
// Multiplied by an unoccluded form factor it estimates the occluded one
// consistently: the plain fraction of rays does not, because near pairs
// (large kernel) are the ones least often blocked, so it darkens every
// partly occluded transfer, most at contacts (issue 12).
#pragma once

#include <hrad/core/math.h>
#include <hrad/core/visibility.h>

#include <cstdint>
#include <span>

namespace hrad {

/// sum of the kernel over unblocked rays / sum over all rays, for rays from
/// points with unit normal `nFrom` to points with unit normal `nTo` (facing
/// them; `twoSidedTo` counts either side of the target). The plain fraction
/// of unblocked rays where every weight is 0.
double kernelWeightedVisibleFraction(std::span<const SegmentQuery> rays,
                                     std::span<const std::uint8_t> blocked, Vec3 nFrom, Vec3 nTo,
                                     bool twoSidedTo = false);

}  // namespace hrad
