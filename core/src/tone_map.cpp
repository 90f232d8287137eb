// Tone-mapping operators for the PNG images.
#include <hrad/core/image.h>
#include <hrad/core/tone_map.h>

#include <algorithm>
#include <cmath>
#include <vector>

namespace hrad {

std::string_view toneMapName(ToneMap op) {
    switch (op) {
        case ToneMap::Clamp:
            return "clamp";
        case ToneMap::Reinhard:
            return "reinhard";
        case ToneMap::Aces:
            return "aces";
    }
    return "clamp";
}

std::optional<ToneMap> parseToneMap(std::string_view name) {
    for (ToneMap op : {ToneMap::Clamp, ToneMap::Reinhard, ToneMap::Aces})
        if (toneMapName(op) == name) return op;
    return std::nullopt;
}

namespace {

// Narkowicz 2015, "ACES Filmic Tone Mapping Curve": a rational fit of the
// ACES RRT + ODT for sRGB; input scaled so that 1 keeps its usual meaning
// of "white" (the fit's own pre-scale 0.6 is folded into the exposure).
double acesFilmic(double x) {
    constexpr double a = 2.51, b = 0.03, c = 2.43, d = 0.59, e = 0.14;
    return x * (a * x + b) / (x * (c * x + d) + e);
}

}  // namespace

Color ToneMapping::apply(Color radiance) const {
    Color v = radiance * exposure;
    for (int c = 0; c < 3; ++c)
        if (!std::isfinite(v[c]) || v[c] < 0.0) v[c] = 0.0;
    switch (op) {
        case ToneMap::Clamp:
            break;
        case ToneMap::Reinhard: {
            const double l = luminance(v);
            if (l > 0.0) v *= 1.0 / (1.0 + l);
            break;
        }
        case ToneMap::Aces:
            for (int c = 0; c < 3; ++c) v[c] = acesFilmic(v[c]);
            break;
    }
    return glm::clamp(v, Color(0.0), Color(1.0));
}

double automaticExposure(const Image& img) {
    std::vector<double> lum;
    lum.reserve(img.pixels.size());
    for (const Color& c : img.pixels) {
        const double l = luminance(c);
        if (std::isfinite(l)) lum.push_back(std::max(l, 0.0));
    }
    if (lum.empty()) return 1.0;
    const std::size_t k = std::min(lum.size() - 1, std::size_t(0.99 * lum.size()));
    std::nth_element(lum.begin(), lum.begin() + std::ptrdiff_t(k), lum.end());
    return lum[k] > 0.0 ? 0.9 / lum[k] : 1.0;
}

}  // namespace hrad
