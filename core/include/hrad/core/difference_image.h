// False-colour pictures of the relative difference between an image and a
// reference image, with a colour bar, as the diff images of pbrt's imgtool
// and Mitsuba's image comparisons show them.
#pragma once

#include <hrad/core/image.h>

#include <filesystem>
#include <vector>

namespace hrad {

/// Signed relative difference of luminance per pixel, (a - r) / (r + eps),
/// with eps = 0.01 of the reference's mean luminance (so black background
/// pixels do not divide by zero). An Error if the sizes differ.
std::vector<double> relativeDifference(const Image& image, const Image& reference);

/// The colour bar's half range: the smallest of 1, 2, 5 x 10^k (at least
/// 1e-4, at most 1) that covers the 99th percentile of |d|.
double differenceRange(const std::vector<double>& d);

/// PNG of `d` (row-major, width x height) in a diverging blue-white-red map
/// (after Moreland 2009) over [-range, range], values outside clipped, with a
/// colour bar below labelled -range, -range/2, 0, +range/2, +range in percent.
void writeDifferencePng(const std::filesystem::path& path, const std::vector<double>& d, int width,
                        int height, double range);

/// relativeDifference, differenceRange and writeDifferencePng in one; the
/// range used.
double writeRelativeDifferencePng(const std::filesystem::path& path, const Image& image,
                                  const Image& reference);

}  // namespace hrad
