// Relative error norms of a solution against a reference, per channel and
// for luminance: the numbers of every error-versus-cost experiment.
#pragma once

#include <hrad/core/math.h>

#include <nlohmann/json.hpp>

#include <span>

namespace hrad::evaluation {

/// A norm is NaN where it is undefined: no points, a reference that is zero
/// at every point with a zero difference, or NaN data; infinite where the
/// reference is zero and the values are not. Neither is ever reported as 0.
struct RelativeErrors {
    double l1 = 0, l2 = 0, max = 0;  ///< sum|d|/sum|r|, sqrt(sum d^2/sum r^2), max|d|/max|r|
    /// sum d / sum |r| for d = value - reference: the mean signed error, a
    /// solution's global dark (< 0) or bright bias.
    double meanSigned = 0;
    bool defined() const;  ///< all three finite
};

struct ErrorReport {
    RelativeErrors channel[3];
    RelativeErrors luminance;
    RelativeErrors rgb;  ///< the three channels pooled into one norm
    std::size_t count = 0;
    bool defined() const;  ///< every norm finite
    /// {points, luminance, rgb, r, g, b}, each {l1, l2, max, mean_signed}; a norm that is
    /// not finite is null.
    nlohmann::json toJson() const;
};

/// Errors of `values` against `reference`, optionally weighted (by area, say);
/// the spans have equal length.
ErrorReport relativeErrors(std::span<const Color> values, std::span<const Color> reference,
                           std::span<const double> weights = {});

}  // namespace hrad::evaluation
