#include <hrad/core/error.h>
#include <hrad/core/error_metrics.h>

namespace hrad {

namespace {

struct Accumulator {
    double absDiff = 0, absRef = 0, sqDiff = 0, sqRef = 0, maxDiff = 0, maxRef = 0;
    void add(double v, double r, double w) {
        const double d = std::abs(v - r);
        absDiff += w * d;
        absRef += w * std::abs(r);
        sqDiff += w * d * d;
        sqRef += w * r * r;
        maxDiff = std::max(maxDiff, d);
        maxRef = std::max(maxRef, std::abs(r));
    }
    RelativeErrors result() const {
        auto ratio = [](double a, double b) { return b > 0 ? a / b : (a > 0 ? kInf : 0.0); };
        return {ratio(absDiff, absRef), std::sqrt(ratio(sqDiff, sqRef)), ratio(maxDiff, maxRef)};
    }
};

nlohmann::json toJson(const RelativeErrors& e) {
    return {{"l1", e.l1}, {"l2", e.l2}, {"max", e.max}};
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

nlohmann::json ErrorReport::toJson() const {
    return {{"points", count},
            {"luminance", hrad::toJson(luminance)},
            {"rgb", hrad::toJson(rgb)},
            {"r", hrad::toJson(channel[0])},
            {"g", hrad::toJson(channel[1])},
            {"b", hrad::toJson(channel[2])}};
}

}  // namespace hrad
