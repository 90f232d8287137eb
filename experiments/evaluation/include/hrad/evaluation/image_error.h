// Image-space error of a rendering against a reference image, over linear
// HDR pixels (EXR or PFM), for convergence studies as in pbrt's
// reference-image option.
#pragma once

#include <hrad/core/image.h>
#include <hrad/evaluation/error_metrics.h>

#include <nlohmann/json.hpp>

namespace hrad::evaluation {

struct ImageError {
    int width = 0, height = 0;
    double rmse = 0;          ///< sqrt(mean over pixels and channels of (a - r)^2)
    double relativeRmse = 0;  ///< rmse / sqrt(mean of r^2): the relative L2 norm of all channels
    ErrorReport norms;        ///< relative L1, L2, max per channel, luminance and pooled RGB
    nlohmann::json toJson() const;
};

/// Error of `image` against `reference`; an Error if their sizes differ or a
/// pixel is not finite.
ImageError imageError(const Image& image, const Image& reference);

}  // namespace hrad::evaluation
