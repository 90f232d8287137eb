// Colour of MGF files (Ward, "The Materials and Geometry Format", 1995):
// CIE 1931 chromaticities, spectra and black bodies, and their conversion to
// the linear RGB that hrad computes in.
//
// A colour here is CIE 1931 XYZ scaled to luminance Y = 1 (MGF colours carry
// hue and saturation only; intensity comes from rd, ed, ...). RGB is linear,
// with the Rec. 709 primaries (ITU-R BT.709: R 0.64 0.33, G 0.30 0.60,
// B 0.15 0.06) and the equal-energy white of MGF (CIE illuminant E, x = y =
// 1/3) as the white point, so that MGF's neutral colour becomes R = G = B
// without any chromatic adaptation (Radiance's mgf2rad does the same with its
// own primaries). Saturated colours may fall outside the Rec. 709 gamut and
// give negative channels; the MGF reader clamps those to 0 with a warning.
#pragma once

#include <hrad/core/math.h>

#include <span>

namespace hrad {

/// XYZ (Y = 1) of CIE xy chromaticity; requires y > 0.
Vec3 cieXyToXyz(double x, double y);

/// Linear RGB (Rec. 709 primaries, white E) of CIE XYZ.
Color xyzToLinearRgb(Vec3 xyz);
/// The inverse of xyzToLinearRgb.
Vec3 linearRgbToXyz(Color rgb);

/// `rgb` brought into [0, max(maxChannel, Y)]^3, where Y >= 0 is its
/// luminance, by mixing it with the grey (Y, Y, Y) as little as needed:
/// luminance and hue are kept, saturation is lost. Inside, it is returned
/// unchanged. MGF colours (xy chromaticities, spectra) often lie outside the
/// Rec. 709 gamut; clipping the channels instead would change luminance.
Color desaturateIntoGamut(Color rgb, double maxChannel);

/// CIE 1931 2-degree XYZ of a spectrum given at `values.size()` (>= 2)
/// evenly spaced wavelengths from lambdaMin to lambdaMax nm (linear in
/// between, zero outside), integrated against the colour-matching functions
/// over 380..780 nm. Not normalised.
Vec3 spectrumToXyz(double lambdaMin, double lambdaMax, std::span<const double> values);

/// XYZ (Y = 1) of a black body at `kelvin` (Planck's law).
Vec3 blackbodyXyz(double kelvin);

}  // namespace hrad
