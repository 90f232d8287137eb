// Images: linear RGB pixels, written as tone-mapped PNG or linear EXR/PFM,
// read back from EXR or PFM.
#pragma once

#include <hrad/core/math.h>

#include <filesystem>
#include <vector>

namespace hrad {

struct Image {
    int width = 0, height = 0;
    std::vector<Color> pixels;  ///< row-major, top row first, linear RGB
    Image() = default;
    Image(int w, int h) : width(w), height(h), pixels(std::size_t(w) * h, Color(0.0)) {}
    Color& at(int x, int y) { return pixels[std::size_t(y) * width + x]; }
    const Color& at(int x, int y) const { return pixels[std::size_t(y) * width + x]; }
};

/// Tone-mapped sRGB PNG: pixels scaled by `exposure` (0 = automatic, mapping
/// the 99th percentile of luminance to 0.9), clamped, sRGB-encoded.
void writePng(const std::filesystem::path& path, const Image& img, double exposure = 0.0);
/// Linear HDR OpenEXR (half float RGB).
void writeExr(const std::filesystem::path& path, const Image& img);
/// Linear HDR portable float map.
void writePfm(const std::filesystem::path& path, const Image& img);
Image readPfm(const std::filesystem::path& path);
/// Linear RGB of an OpenEXR file (its data window; alpha is dropped).
Image readExr(const std::filesystem::path& path);
/// readExr or readPfm by the extension (.exr, .pfm); an Error for any other.
Image readImage(const std::filesystem::path& path);

}  // namespace hrad
