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

/// The visible fraction of an unoccluded form factor `unoccluded` (> 0) as
/// 1 - F_blocked / unoccluded, where F_blocked = toArea * mean over all rays
/// of blocked * cos_x cos_y / (pi r^2) estimates by Monte Carlo the part of
/// the form factor that the rays find occluded (the rays' ends uniform by
/// area on the receiver, or one receiving point, and on a target of area
/// `toArea`); clamped to [0, 1]. A difference estimator: unbiased before the
/// clamp, and its spread comes from the occluded pairs alone. The ratio of
/// kernel sums above is not: area-uniform samples rarely land where the
/// kernel peaks (the near pairs, which are the ones least often blocked), so
/// the ratio of a few rays reads the visibility of the far pairs, and
/// darkens every transfer whose near part is open (issue 11: box sides in a
/// room of boxes 25% too dark at 16 rays). The kernel-weighted ratio where
/// `unoccluded` is not positive.
double visibleFractionByDifference(std::span<const SegmentQuery> rays,
                                   std::span<const std::uint8_t> blocked, Vec3 nFrom, Vec3 nTo,
                                   double toArea, double unoccluded, bool twoSidedTo = false);

}  // namespace hrad
