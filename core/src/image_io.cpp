// Image files: tone-mapped PNG (stb_image_write), linear OpenEXR and PFM.
#include <hrad/core/error.h>
#include <hrad/core/image.h>

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wsign-compare"
#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb_image_write.h>
#pragma GCC diagnostic pop

#include <ImfHeader.h>
#include <ImfRgba.h>
#include <ImfRgbaFile.h>
#include <ImfStringAttribute.h>

#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>

namespace hrad {

namespace {

void checkImage(const std::filesystem::path& path, const Image& img) {
    if (img.width <= 0 || img.height <= 0 ||
        img.pixels.size() != std::size_t(img.width) * img.height)
        throw Error(fmt::format("{}: image has inconsistent size {} x {}", path.string(), img.width,
                                img.height));
}

// IEC 61966-2-1 sRGB transfer function.
double srgbEncode(double c) {
    return c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1.0 / 2.4) - 0.055;
}

}  // namespace

void writeDisplayPng(const std::filesystem::path& path, const Image& display) {
    checkImage(path, display);
    std::vector<std::uint8_t> bytes(std::size_t(display.width) * display.height * 3);
    for (std::size_t i = 0; i < display.pixels.size(); ++i) {
        for (int c = 0; c < 3; ++c) {
            double v = display.pixels[i][c];
            if (!std::isfinite(v)) v = 0.0;
            v = srgbEncode(std::clamp(v, 0.0, 1.0));
            bytes[3 * i + c] = std::uint8_t(std::lround(std::clamp(v, 0.0, 1.0) * 255.0));
        }
    }
    if (!stbi_write_png(path.string().c_str(), display.width, display.height, 3, bytes.data(),
                        display.width * 3))
        throw Error(fmt::format("{}: cannot write PNG", path.string()));
}

void writePng(const std::filesystem::path& path, const Image& img, const ToneMapping& tm) {
    checkImage(path, img);
    Image display(img.width, img.height);
    for (std::size_t i = 0; i < img.pixels.size(); ++i) display.pixels[i] = tm.apply(img.pixels[i]);
    writeDisplayPng(path, display);
}

void writeExr(const std::filesystem::path& path, const Image& img,
              const ImageAttributes& attributes) {
    checkImage(path, img);
    std::vector<Imf::Rgba> px(img.pixels.size());
    for (std::size_t i = 0; i < px.size(); ++i) {
        const Color& c = img.pixels[i];
        px[i] = Imf::Rgba(half(float(c.x)), half(float(c.y)), half(float(c.z)), half(1.0f));
    }
    try {
        Imf::Header header(img.width, img.height);
        for (const auto& [name, text] : attributes) header.insert(name, Imf::StringAttribute(text));
        Imf::RgbaOutputFile file(path.string().c_str(), header, Imf::WRITE_RGB);
        file.setFrameBuffer(px.data(), 1, std::size_t(img.width));
        file.writePixels(img.height);
    } catch (const std::exception& e) {
        throw Error(fmt::format("{}: cannot write OpenEXR: {}", path.string(), e.what()));
    }
}

// PFM (Portable Float Map): "PF\n<w> <h>\n<scale>\n" then rows bottom to top,
// RGB float32; a negative scale means little-endian data.
void writePfm(const std::filesystem::path& path, const Image& img) {
    checkImage(path, img);
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    if (!f) throw Error(fmt::format("{}: cannot open for writing", path.string()));
    const bool little = std::endian::native == std::endian::little;
    f << "PF\n" << img.width << " " << img.height << "\n" << (little ? "-1.0" : "1.0") << "\n";
    std::vector<float> row(std::size_t(img.width) * 3);
    for (int y = img.height - 1; y >= 0; --y) {
        for (int x = 0; x < img.width; ++x)
            for (int c = 0; c < 3; ++c) row[std::size_t(x) * 3 + c] = float(img.at(x, y)[c]);
        f.write(reinterpret_cast<const char*>(row.data()), std::streamsize(row.size() * 4));
    }
    f.flush();
    if (!f) throw Error(fmt::format("{}: write failed", path.string()));
}

Image readPfm(const std::filesystem::path& path) {
    std::ifstream f(path, std::ios::binary);
    if (!f) throw Error(fmt::format("{}: cannot open", path.string()));
    std::string magic;
    int w = 0, h = 0;
    double scale = 0.0;
    f >> magic >> w >> h >> scale;
    if (!f || (magic != "PF" && magic != "Pf") || w <= 0 || h <= 0 || scale == 0.0)
        throw Error(fmt::format("{}: not a PFM file", path.string()));
    f.get();  // the single whitespace after the header
    const int channels = magic == "PF" ? 3 : 1;
    // The header's size against the bytes that follow it, before allocating.
    std::error_code ec;
    const std::uintmax_t fileBytes = std::filesystem::file_size(path, ec);
    const std::streamoff at = f.tellg();
    const double needed = double(w) * double(h) * channels * 4.0;
    if (ec || at < 0 || needed > double(fileBytes) - double(at))
        throw Error(fmt::format(
            "{}: the PFM header claims {} x {} pixels ({:.4g} bytes), but the "
            "file holds {} bytes after it",
            path.string(), w, h, needed, ec || at < 0 ? 0 : fileBytes - std::uintmax_t(at)));
    const bool fileLittle = scale < 0.0;
    const bool swap = fileLittle != (std::endian::native == std::endian::little);
    Image img(w, h);
    std::vector<float> row(std::size_t(w) * channels);
    for (int y = h - 1; y >= 0; --y) {
        f.read(reinterpret_cast<char*>(row.data()), std::streamsize(row.size() * 4));
        if (!f) throw Error(fmt::format("{}: truncated PFM data", path.string()));
        if (swap)
            for (float& v : row) {
                std::uint32_t u;
                std::memcpy(&u, &v, 4);
                u = __builtin_bswap32(u);
                std::memcpy(&v, &u, 4);
            }
        for (int x = 0; x < w; ++x)
            img.at(x, y) =
                channels == 3 ? Color(row[3 * x], row[3 * x + 1], row[3 * x + 2]) : Color(row[x]);
    }
    return img;
}

Image readExr(const std::filesystem::path& path) {
    try {
        Imf::RgbaInputFile file(path.string().c_str());
        const Imath::Box2i dw = file.dataWindow();
        const int w = dw.max.x - dw.min.x + 1, h = dw.max.y - dw.min.y + 1;
        if (w <= 0 || h <= 0) throw Error(fmt::format("{}: empty OpenEXR image", path.string()));
        std::vector<Imf::Rgba> px(std::size_t(w) * h);
        // The frame buffer is addressed by data-window coordinates.
        file.setFrameBuffer(px.data() - dw.min.x - std::ptrdiff_t(dw.min.y) * w, 1, std::size_t(w));
        file.readPixels(dw.min.y, dw.max.y);
        Image img(w, h);
        for (std::size_t i = 0; i < px.size(); ++i)
            img.pixels[i] = Color(float(px[i].r), float(px[i].g), float(px[i].b));
        return img;
    } catch (const Error&) {
        throw;
    } catch (const std::exception& e) {
        throw Error(fmt::format("{}: cannot read OpenEXR: {}", path.string(), e.what()));
    }
}

Image readImage(const std::filesystem::path& path) {
    std::string ext = path.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return std::tolower(c); });
    if (ext == ".exr") return readExr(path);
    if (ext == ".pfm") return readPfm(path);
    throw Error(fmt::format("{}: not a linear HDR image (expected .exr or .pfm)", path.string()));
}

}  // namespace hrad
