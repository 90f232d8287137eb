// Radiosity as textures (Bastos, Goslin and Zhang 1997): one chart of
// texels per patch over the patch's bounding rectangle in its own frame,
// packed into atlas pages, sampled from any field "value at (patch, u, v)"
// and reconstructed with bicubic filtering when rendered.
#pragma once

#include <hrad/core/image.h>
#include <hrad/core/render.h>
#include <hrad/core/scene.h>

#include <cstddef>
#include <functional>
#include <span>
#include <vector>

namespace hrad {

/// A colour at a point (u, v) of a patch's plane, in the patch's frame
/// (Patch::frame, Patch::local). The texture baker asks for points of the
/// patch's bounding rectangle and its gutter, so the function must answer
/// for points of the plane outside the polygon too (a solution clamps them
/// to the polygon; an analytic field extrapolates). Whatever represents a
/// solution (element values, the display mesh, a basis) plugs in here.
using PatchFieldFn = std::function<Color(int patch, Vec2 uv)>;

/// How charts are laid out. Defaults suit the Cornell box: about 250 texels
/// along a wall.
struct TextureAtlasOptions {
    /// Texel spacing as a fraction of the scene diameter (so a scene in mm
    /// and the same in m get the same atlas); a chart has at least 2 x 2
    /// texels whatever its patch's size.
    double texelSize = 0.0025;
    /// Texels around each chart beyond its border texels, filled from the
    /// field outside the patch: bicubic filtering needs 1; 2 more keep
    /// bilinear filtering and one mipmap level of a viewer from bleeding
    /// into the neighbouring chart.
    int gutter = 2;
    /// Width and largest height of a page in texels; a chart that does not
    /// fit is an error naming the patch.
    int pageSize = 2048;
};

/// One patch's texels: texel (i, j), i in [-gutter, nx + gutter), j likewise,
/// has its centre at uv = lo + (i * spacing.x, j * spacing.y) in the patch's
/// frame, so the border texels i = 0 and i = nx - 1 lie on the edges of the
/// patch's bounding rectangle. It occupies page pixels x0 + gutter + i,
/// y0 + gutter + j (rows top first).
struct TextureChart {
    int patch = -1;
    int page = -1;
    int x0 = 0, y0 = 0;  ///< top-left pixel of the chart, gutter included
    int nx = 2, ny = 2;  ///< texels across the bounding rectangle, >= 2
    int gutter = 1;
    Vec2 lo{0.0};       ///< lower corner of the bounding rectangle
    Vec2 spacing{1.0};  ///< texel spacing along u and v, in scene units

    int width() const { return nx + 2 * gutter; }   ///< pixels, gutter included
    int height() const { return ny + 2 * gutter; }  ///< pixels, gutter included
    std::size_t texels() const { return std::size_t(width()) * height(); }
    /// Continuous texel coordinates of uv: (i, j) at texel centres.
    Vec2 texelCoord(Vec2 uv) const { return (uv - lo) / spacing; }
    Vec2 texelCentre(int i, int j) const { return lo + Vec2(i, j) * spacing; }
    /// Page pixel coordinates of uv (pixel centres at half-integers).
    Vec2 pixelCoord(Vec2 uv) const {
        return Vec2(x0 + gutter + 0.5, y0 + gutter + 0.5) + texelCoord(uv);
    }
};

/// Charts of every patch and the pages that hold them. Page pixels are the
/// field's values (for a solution, radiance B / pi, linear RGB); pixels of
/// no chart are black.
struct TextureAtlas {
    std::vector<TextureChart> charts;  ///< one per patch, by patch index
    std::vector<Image> pages;          ///< all pageWidth wide, each as high as it is filled

    /// Texels of all charts, gutters included: the storage a renderer pays.
    std::size_t texels() const;
    /// Texel (i, j) of a chart; i and j may lie in the gutter.
    const Color& texel(const TextureChart& c, int i, int j) const {
        return pages[c.page].at(c.x0 + c.gutter + i, c.y0 + c.gutter + j);
    }
    /// The texel whose centre is nearest to uv (exact at texel centres).
    Color nearest(int patch, Vec2 uv) const;
    /// Bilinear interpolation of the four texels around uv.
    Color bilinear(int patch, Vec2 uv) const;
    /// Bicubic reconstruction (Bastos et al. 1997) with the cubic
    /// convolution kernel of Keys 1981 (a = -1/2), separable over the 4 x 4
    /// texels around uv: it interpolates the texels and reproduces every
    /// polynomial of degree 2 in u and v exactly. uv outside the bounding
    /// rectangle is clamped to it.
    Color bicubic(int patch, Vec2 uv) const;
};

/// Chart sizes for the texel spacing `texelSize[p]` (scene units) of each
/// patch, shelf-packed (tallest first) into pages `pageSize` wide. No two
/// charts overlap, gutters included. Throws Error for a chart larger than a
/// page or a spacing that is not positive.
TextureAtlas layoutTextureAtlas(const Scene& scene, std::span<const double> texelSize, int gutter,
                                int pageSize);
/// Every texel of every chart set to `field` at its centre (gutters too);
/// in parallel over charts, the same for any thread count.
void fillTextureAtlas(TextureAtlas& atlas, const PatchFieldFn& field);
/// layoutTextureAtlas with options.texelSize * scene.diameter() for every
/// patch, then fillTextureAtlas.
TextureAtlas bakeTextureAtlas(const Scene& scene, const PatchFieldFn& field,
                              const TextureAtlasOptions& options = {});
/// Throws Error naming the option for values out of range.
void checkTextureAtlasOptions(const TextureAtlasOptions& options);

/// The nearest point of the convex polygon `poly` (either orientation) to q:
/// q itself inside.
Vec2 closestPointInConvex2d(std::span<const Vec2> poly, Vec2 q);

/// Shading for render(): the atlas's bicubic reconstruction at the hit
/// point, negative lobes of the kernel clamped to 0. The atlas holds the
/// radiance shown. `scene` and `atlas` must outlive the function.
ShadeFn textureShade(const Scene& scene, const TextureAtlas& atlas);

}  // namespace hrad
