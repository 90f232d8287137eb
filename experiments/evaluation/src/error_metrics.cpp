#include <hrad/core/error.h>
#include <hrad/evaluation/error_metrics.h>

#include <cmath>
#include <limits>

namespace hrad::evaluation {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Accumulator {
    double absDiff = 0, signedDiff = 0, absRef = 0, sqDiff = 0, sqRef = 0, maxDiff = 0, maxRef = 0;
    void add(double v, double r, double w) {
        const double d = std::abs(v - r);
        absDiff += w * d;
        signedDiff += w * (v - r);
        absRef += w * std::abs(r);
        sqDiff += w * d * d;
        sqRef += w * r * r;
        // std::max would drop a NaN; a NaN value or reference makes the norm NaN.
        maxDiff = std::isnan(d) || std::isnan(maxDiff) ? kNaN : std::max(maxDiff, d);
        maxRef = std::isnan(r) || std::isnan(maxRef) ? kNaN : std::max(maxRef, std::abs(r));
    }
    RelativeErrors result() const {
        // A reference that is zero at every point, or no points at all, leaves
        // the relative error undefined (NaN), never 0; NaN data stays NaN.
        auto ratio = [](double a, double b) { return b > 0 ? a / b : (a > 0 ? kInf : kNaN); };
        return {ratio(absDiff, absRef), std::sqrt(ratio(sqDiff, sqRef)), ratio(maxDiff, maxRef),
                absRef > 0 ? signedDiff / absRef : kNaN};
    }
};

nlohmann::json number(double x) {
    return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr);
}

nlohmann::json toJson(const RelativeErrors& e) {
    return {{"l1", number(e.l1)},
            {"l2", number(e.l2)},
            {"max", number(e.max)},
            {"mean_signed", number(e.meanSigned)}};
}

}  // namespace

ErrorReport relativeErrors(std::span<const Color> values, std::span<const Color> reference,
                           std::span<const double> weights) {
    HRAD_ASSERT(values.size() == reference.size());
    HRAD_ASSERT(weights.empty() || weights.size() == values.size());
    Accumulator ch[3], lum, rgb;
    for (std::size_t i = 0; i < values.size(); ++i) {
        const double w = weights.empty() ? 1.0 : weights[i];
        for (int c = 0; c < 3; ++c) {
            ch[c].add(values[i][c], reference[i][c], w);
            rgb.add(values[i][c], reference[i][c], w);
        }
        lum.add(luminance(values[i]), luminance(reference[i]), w);
    }
    ErrorReport r;
    for (int c = 0; c < 3; ++c) r.channel[c] = ch[c].result();
    r.luminance = lum.result();
    r.rgb = rgb.result();
    r.count = values.size();
    return r;
}

bool RelativeErrors::defined() const {
    return std::isfinite(l1) && std::isfinite(l2) && std::isfinite(max);
}

bool ErrorReport::defined() const {
    for (const RelativeErrors& e : channel)
        if (!e.defined()) return false;
    return luminance.defined() && rgb.defined();
}

nlohmann::json ErrorReport::toJson() const {
    return {{"points", count},
            {"luminance", hrad::evaluation::toJson(luminance)},
            {"rgb", hrad::evaluation::toJson(rgb)},
            {"r", hrad::evaluation::toJson(channel[0])},
            {"g", hrad::evaluation::toJson(channel[1])},
            {"b", hrad::evaluation::toJson(channel[2])}};
}

}  // namespace hrad::evaluation
