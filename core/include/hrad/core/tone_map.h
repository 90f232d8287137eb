// Display transforms: radiance to display-referred values in [0,1] before
// the sRGB encoding of a PNG. The linear EXR/PFM images are never tone-mapped.
#pragma once

#include <hrad/core/math.h>

#include <optional>
#include <string>
#include <string_view>

namespace hrad {

struct Image;

enum class ToneMap {
    Clamp,     ///< exposure * L, clamped to [0,1] (Mitsuba's and pbrt's default)
    Reinhard,  ///< L' = L / (1 + L) on luminance, hue kept (Reinhard et al. 2002, eq. 3)
    Aces,      ///< filmic: Narkowicz 2015's fit of the ACES reference rendering transform
};

std::string_view toneMapName(ToneMap op);
/// "clamp", "reinhard" or "aces"; nullopt for any other name.
std::optional<ToneMap> parseToneMap(std::string_view name);

/// Radiance to display: pixel values times `exposure`, then the operator.
struct ToneMapping {
    ToneMap op = ToneMap::Clamp;
    double exposure = 1.0;  ///< a scale on radiance (not stops); 1 shows radiance 1 as white
    /// Display-referred linear value in [0,1] per channel; NaN and negative map to 0.
    Color apply(Color radiance) const;
};

/// The exposure at which the 99th percentile of the image's luminance maps to
/// 0.9 (1 for a black image): what `--exposure 0` asks for.
double automaticExposure(const Image& img);

}  // namespace hrad
