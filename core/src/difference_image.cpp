// False-colour relative-difference images with a colour bar and a 5x7
// bitmap font for its labels.
#include <hrad/core/difference_image.h>
#include <hrad/core/error.h>

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

namespace hrad {

std::vector<double> relativeDifference(const Image& image, const Image& reference) {
    if (image.width != reference.width || image.height != reference.height)
        throw Error(fmt::format("image is {} x {}, reference {} x {}", image.width, image.height,
                                reference.width, reference.height));
    double mean = 0.0;
    for (const Color& c : reference.pixels) mean += luminance(c);
    mean /= double(std::max<std::size_t>(reference.pixels.size(), 1));
    const double eps = std::max(0.01 * mean, 1e-300);
    std::vector<double> d(image.pixels.size());
    for (std::size_t i = 0; i < d.size(); ++i) {
        const double r = luminance(reference.pixels[i]);
        d[i] = (luminance(image.pixels[i]) - r) / (std::abs(r) + eps);
        if (!std::isfinite(d[i])) d[i] = 0.0;
    }
    return d;
}

double differenceRange(const std::vector<double>& d) {
    std::vector<double> a(d.size());
    std::transform(d.begin(), d.end(), a.begin(), [](double v) { return std::abs(v); });
    double p99 = 0.0;
    if (!a.empty()) {
        const std::size_t k = std::min(a.size() - 1, std::size_t(0.99 * a.size()));
        std::nth_element(a.begin(), a.begin() + std::ptrdiff_t(k), a.end());
        p99 = a[k];
    }
    for (double decade = 1e-4;; decade *= 10.0)
        for (double m : {1.0, 2.0, 5.0})
            if (m * decade >= p99 || m * decade >= 1.0) return m * decade;
}

namespace {

using Rgb = std::array<double, 3>;

// Diverging cool-warm map (Moreland 2009, "Diverging color maps for
// scientific visualization"), sampled at five points, sRGB-encoded.
Rgb coolWarm(double t) {
    static constexpr std::array<Rgb, 5> kStops = {
        {{59, 76, 192}, {141, 176, 254}, {221, 221, 221}, {244, 154, 123}, {180, 4, 38}}};
    t = std::clamp(t, 0.0, 1.0) * 4.0;
    const int i = std::min(int(t), 3);
    const double f = t - i;
    Rgb c;
    for (int k = 0; k < 3; ++k) c[k] = (1 - f) * kStops[i][k] + f * kStops[i + 1][k];
    return c;
}

// The HD44780 5x7 glyphs of the characters a colour bar needs; each row's
// five low bits, most significant at the left.
const std::array<std::uint8_t, 7>* glyph(char ch) {
    static constexpr std::string_view kChars = "0123456789+-.%";
    static constexpr std::array<std::array<std::uint8_t, 7>, 14> kGlyphs = {{
        {0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E},
        {0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E},
        {0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F},
        {0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E},
        {0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02},
        {0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E},
        {0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E},
        {0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08},
        {0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E},
        {0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C},
        {0x00, 0x04, 0x04, 0x1F, 0x04, 0x04, 0x00},
        {0x00, 0x00, 0x00, 0x1F, 0x00, 0x00, 0x00},
        {0x00, 0x00, 0x00, 0x00, 0x00, 0x0C, 0x0C},
        {0x18, 0x19, 0x02, 0x04, 0x08, 0x13, 0x03},
    }};
    const auto i = kChars.find(ch);
    return i == std::string_view::npos ? nullptr : &kGlyphs[i];
}

struct Canvas {
    Image px;  // display-referred values in [0,1]
    void set(int x, int y, Rgb c) {
        if (x >= 0 && y >= 0 && x < px.width && y < px.height)
            px.at(x, y) = Color(c[0], c[1], c[2]) / 255.0;
    }
    // Text of height 7 * scale, centred on cx, its top at y; clipped to the
    // canvas (the end labels are moved inside).
    void text(const std::string& s, int cx, int y, int scale) {
        const int w = int(s.size()) * 6 * scale - scale;
        int x0 = std::clamp(cx - w / 2, 0, std::max(px.width - w, 0));
        for (char ch : s) {
            if (const auto* g = glyph(ch))
                for (int r = 0; r < 7; ++r)
                    for (int c = 0; c < 5; ++c)
                        if ((*g)[r] >> (4 - c) & 1)
                            for (int dy = 0; dy < scale; ++dy)
                                for (int dx = 0; dx < scale; ++dx)
                                    set(x0 + c * scale + dx, y + r * scale + dy, {0, 0, 0});
            x0 += 6 * scale;
        }
    }
};

// Decoded sRGB (the canvas holds display-linear values for writeDisplayPng).
double srgbDecode(double v) {
    v /= 255.0;
    return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4);
}

std::string percent(double v) {
    if (v == 0.0) return "0";
    return fmt::format("{}{:g}%", v > 0 ? "+" : "-", std::abs(v) * 100.0);
}

}  // namespace

void writeDifferencePng(const std::filesystem::path& path, const std::vector<double>& d, int width,
                        int height, double range) {
    if (width <= 0 || height <= 0 || d.size() != std::size_t(width) * height || !(range > 0.0))
        throw Error(fmt::format("{}: inconsistent difference image", path.string()));
    const int scale = std::max(1, width / 320);
    const int gap = 4 * scale, bar = 12 * scale, label = 7 * scale;
    Canvas cv{Image(width, height + gap + bar + gap + label + gap)};
    for (Color& c : cv.px.pixels) c = Color(1.0);
    auto put = [&](int x, int y, Rgb c) {
        for (double& v : c) v = srgbDecode(v) * 255.0;
        cv.set(x, y, c);
    };
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x)
            put(x, y, coolWarm(0.5 + 0.5 * d[std::size_t(y) * width + x] / range));
    // The bar spans the image's width less a margin for the end labels.
    const int margin = std::min(width / 8, 4 * 6 * scale);
    const int x0 = margin, x1 = std::max(width - margin, x0 + 1);
    const int yb = height + gap;
    for (int x = x0; x < x1; ++x) {
        const Rgb c = coolWarm(double(x - x0) / double(x1 - x0 - 1 > 0 ? x1 - x0 - 1 : 1));
        for (int y = yb; y < yb + bar; ++y) put(x, y, c);
    }
    for (int k = 0; k <= 4; ++k) {
        const int x = x0 + int(std::lround(k * (x1 - 1 - x0) / 4.0));
        for (int y = yb + bar; y < yb + bar + gap / 2; ++y) cv.set(x, y, {0, 0, 0});
        cv.text(percent((k - 2) * range / 2.0), x, yb + bar + gap, scale);
    }
    writeDisplayPng(path, cv.px);
}

double writeRelativeDifferencePng(const std::filesystem::path& path, const Image& image,
                                  const Image& reference) {
    const std::vector<double> d = relativeDifference(image, reference);
    const double range = differenceRange(d);
    writeDifferencePng(path, d, image.width, image.height, range);
    return range;
}

}  // namespace hrad
