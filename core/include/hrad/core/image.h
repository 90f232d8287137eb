// Images: linear RGB pixels, written as tone-mapped PNG or linear EXR/PFM,
// read back from EXR or PFM.
#pragma once

#include <hrad/core/math.h>
#include <hrad/core/tone_map.h>

#include <filesystem>
#include <string>
#include <utility>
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

/// Tone-mapped sRGB PNG: each pixel through `tm` (exposure, operator), then
/// the sRGB transfer function (IEC 61966-2-1), 8 bits.
void writePng(const std::filesystem::path& path, const Image& img, const ToneMapping& tm = {});
/// sRGB PNG of display-referred linear values in [0,1] (already tone-mapped).
void writeDisplayPng(const std::filesystem::path& path, const Image& display);
/// Header attributes of an EXR file, as (name, text) pairs.
using ImageAttributes = std::vector<std::pair<std::string, std::string>>;
/// Linear HDR OpenEXR (half float RGB), with `attributes` as string
/// attributes of its header (shown by `exrheader`).
void writeExr(const std::filesystem::path& path, const Image& img,
              const ImageAttributes& attributes = {});
/// Linear HDR portable float map.
void writePfm(const std::filesystem::path& path, const Image& img);
Image readPfm(const std::filesystem::path& path);
/// Linear RGB of an OpenEXR file (its data window; alpha is dropped).
Image readExr(const std::filesystem::path& path);
/// readExr or readPfm by the extension (.exr, .pfm); an Error for any other.
Image readImage(const std::filesystem::path& path);

}  // namespace hrad
