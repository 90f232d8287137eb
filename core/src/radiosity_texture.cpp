// Radiosity textures: chart layout, shelf packing, baking and the
// reconstruction filters (nearest, bilinear, bicubic after Keys 1981).
#include <hrad/core/error.h>
#include <hrad/core/radiosity_texture.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>

namespace hrad {

namespace {

// Keys 1981, eq. 15 with a = -1/2: the weights of the four taps at offsets
// -1, 0, 1, 2 from the texel left of the sample, at fraction t in [0, 1].
std::array<double, 4> keysWeights(double t) {
    const double t2 = t * t, t3 = t2 * t;
    return {0.5 * (-t3 + 2.0 * t2 - t), 0.5 * (3.0 * t3 - 5.0 * t2 + 2.0),
            0.5 * (-3.0 * t3 + 4.0 * t2 + t), 0.5 * (t3 - t2)};
}

// The cell [i, i + 1] holding coordinate x of a chart with n texels, and
// the fraction within it; x is clamped to [0, n - 1].
std::pair<int, double> cell(double x, int n) {
    x = std::clamp(x, 0.0, double(n - 1));
    const int i = std::min(int(std::floor(x)), n - 2);
    return {i, x - i};
}

}  // namespace

std::size_t TextureAtlas::texels() const {
    std::size_t n = 0;
    for (const TextureChart& c : charts) n += c.texels();
    return n;
}

Color TextureAtlas::nearest(int patch, Vec2 uv) const {
    const TextureChart& c = charts[std::size_t(patch)];
    const Vec2 t = c.texelCoord(uv);
    const int i = std::clamp(int(std::lround(t.x)), 0, c.nx - 1);
    const int j = std::clamp(int(std::lround(t.y)), 0, c.ny - 1);
    return texel(c, i, j);
}

Color TextureAtlas::bilinear(int patch, Vec2 uv) const {
    const TextureChart& c = charts[std::size_t(patch)];
    const Vec2 t = c.texelCoord(uv);
    const auto [i, fx] = cell(t.x, c.nx);
    const auto [j, fy] = cell(t.y, c.ny);
    const Color top = (1.0 - fx) * texel(c, i, j) + fx * texel(c, i + 1, j);
    const Color bottom = (1.0 - fx) * texel(c, i, j + 1) + fx * texel(c, i + 1, j + 1);
    return (1.0 - fy) * top + fy * bottom;
}

Color TextureAtlas::bicubic(int patch, Vec2 uv) const {
    const TextureChart& c = charts[std::size_t(patch)];
    const Vec2 t = c.texelCoord(uv);
    const auto [i, fx] = cell(t.x, c.nx);
    const auto [j, fy] = cell(t.y, c.ny);
    const std::array<double, 4> wx = keysWeights(fx), wy = keysWeights(fy);
    Color sum(0.0);
    for (int b = 0; b < 4; ++b) {
        Color row(0.0);
        for (int a = 0; a < 4; ++a) row += wx[std::size_t(a)] * texel(c, i - 1 + a, j - 1 + b);
        sum += wy[std::size_t(b)] * row;
    }
    return sum;
}

void checkTextureAtlasOptions(const TextureAtlasOptions& o) {
    if (!(o.texelSize > 0.0) || !(o.texelSize <= 1.0))
        throw Error(
            fmt::format("--texel-size {}: must be within (0, 1] (a fraction of the scene "
                        "diameter)",
                        o.texelSize));
    if (o.gutter < 1 || o.gutter > 64)
        throw Error(
            fmt::format("--texture-gutter {}: must be within 1..64 texels (bicubic "
                        "filtering reads 1 texel beyond a chart's border)",
                        o.gutter));
    if (o.pageSize < 16 || o.pageSize > 16384)
        throw Error(fmt::format("--texture-page {}: must be within 16..16384 texels", o.pageSize));
}

TextureAtlas layoutTextureAtlas(const Scene& scene, std::span<const double> texelSize, int gutter,
                                int pageSize) {
    HRAD_ASSERT(texelSize.size() == scene.patches.size(), "one texel size per patch");
    TextureAtlas atlas;
    atlas.charts.resize(scene.patches.size());
    for (std::size_t p = 0; p < scene.patches.size(); ++p) {
        const Patch& patch = scene.patches[p];
        const double s = texelSize[p];
        if (!(s > 0.0) || !std::isfinite(s))
            throw Error(fmt::format("patch {}: texel size {} is not positive", p, s));
        Vec2 lo(kInf), hi(-kInf);
        for (const Vec2& q : patch.local) {
            lo = glm::min(lo, q);
            hi = glm::max(hi, q);
        }
        TextureChart& c = atlas.charts[p];
        c.patch = int(p);
        c.gutter = gutter;
        c.lo = lo;
        const Vec2 extent = hi - lo;
        // Border texel centres on the rectangle's edges, spacing at most s.
        auto count = [&](double e) {
            return int(std::min(std::ceil(e / s - 1e-9) + 1.0, double(pageSize) + 1.0));
        };
        c.nx = std::max(2, count(extent.x));
        c.ny = std::max(2, count(extent.y));
        c.spacing = Vec2(extent.x / (c.nx - 1), extent.y / (c.ny - 1));
        if (c.width() > pageSize || c.height() > pageSize)
            throw Error(
                fmt::format("patch {}: its texture chart would be {} x {} texels, more than a page "
                            "of {} (raise "
                            "--texel-size or --texture-page)",
                            p, c.width(), c.height(), pageSize));
    }

    // Shelf packing: tallest charts first, left to right along a shelf, a
    // new shelf below when a chart does not fit, a new page below the last.
    std::vector<int> order(atlas.charts.size());
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
        return atlas.charts[std::size_t(a)].height() > atlas.charts[std::size_t(b)].height();
    });
    std::vector<int> pageHeights;
    int x = 0, shelfY = 0, shelfH = 0;
    for (int id : order) {
        TextureChart& c = atlas.charts[std::size_t(id)];
        if (pageHeights.empty()) pageHeights.push_back(0);
        if (x + c.width() > pageSize) {
            shelfY += shelfH;
            x = 0;
            shelfH = 0;
        }
        if (shelfY + c.height() > pageSize) {
            pageHeights.push_back(0);
            shelfY = 0;
            x = 0;
            shelfH = 0;
        }
        c.page = int(pageHeights.size()) - 1;
        c.x0 = x;
        c.y0 = shelfY;
        x += c.width();
        shelfH = std::max(shelfH, c.height());
        pageHeights.back() = std::max(pageHeights.back(), shelfY + c.height());
    }
    for (int h : pageHeights) atlas.pages.emplace_back(pageSize, h);
    return atlas;
}

void fillTextureAtlas(TextureAtlas& atlas, const PatchFieldFn& field) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, atlas.charts.size()),
                      [&](const tbb::blocked_range<std::size_t>& r) {
                          for (std::size_t k = r.begin(); k != r.end(); ++k) {
                              const TextureChart& c = atlas.charts[k];
                              Image& page = atlas.pages[std::size_t(c.page)];
                              for (int j = -c.gutter; j < c.ny + c.gutter; ++j)
                                  for (int i = -c.gutter; i < c.nx + c.gutter; ++i)
                                      page.at(c.x0 + c.gutter + i, c.y0 + c.gutter + j) =
                                          field(c.patch, c.texelCentre(i, j));
                          }
                      });
}

TextureAtlas bakeTextureAtlas(const Scene& scene, const PatchFieldFn& field,
                              const TextureAtlasOptions& options) {
    checkTextureAtlasOptions(options);
    const std::vector<double> sizes(scene.patches.size(), options.texelSize * scene.diameter());
    TextureAtlas atlas = layoutTextureAtlas(scene, sizes, options.gutter, options.pageSize);
    fillTextureAtlas(atlas, field);
    return atlas;
}

Vec2 closestPointInConvex2d(std::span<const Vec2> poly, Vec2 q) {
    if (pointInConvex2d(poly, q)) return q;
    Vec2 best = poly.empty() ? q : poly[0];
    double bestD = kInf;
    for (std::size_t i = 0; i < poly.size(); ++i) {
        const Vec2 a = poly[i], b = poly[(i + 1) % poly.size()];
        const Vec2 ab = b - a;
        const double len2 = glm::dot(ab, ab);
        const double t = len2 > 0.0 ? std::clamp(glm::dot(q - a, ab) / len2, 0.0, 1.0) : 0.0;
        const Vec2 p = a + t * ab;
        const double d = glm::dot(q - p, q - p);
        if (d < bestD) {
            bestD = d;
            best = p;
        }
    }
    return best;
}

ShadeFn textureShade(const Scene& scene, const TextureAtlas& atlas) {
    return [&scene, &atlas](int patch, Vec3 point) {
        const Vec2 uv = scene.patches[std::size_t(patch)].frame.toLocal(point);
        return glm::max(atlas.bicubic(patch, uv), Color(0.0));
    };
}

}  // namespace hrad
