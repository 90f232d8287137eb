// The display mode of each patch: vertex colours on the solution's mesh, a
// radiosity texture, or higher-order cells, whichever meets an error
// tolerance at the lowest rendering cost.
//
// Cost model (in triangles): a patch shown with vertex colours costs the
// triangles of its elements (an element with k corners is k - 2); a
// textured patch costs the triangles of its polygon plus `texelCost` per
// texel of its chart, gutter included; a patch shown as higher-order cells
// costs the cells' own triangles (1 per Lagrange triangle, 2 per quad: a
// renderer evaluates the polynomial per pixel, as image.png's ray tracer
// does) plus `texelCost` per node, a colour sample like a texel
// (LagrangeField::triangles, nodes). The default texelCost = 1/8 weighs memory: a triangle of
// an indexed mesh with float positions and RGB float colours takes about
// 24 bytes (half a 24-byte vertex and three 4-byte indices), an RGB8 texel
// 3 bytes.
//
// Error: the largest difference of luminance between a mode's
// reconstruction and the solution shown (`field`), at the corners and
// centroids of the patch's elements, relative to the patch's mean
// luminance there (at least 1% of the scene's). Vertex colours are the
// solution shown, so their error is 0 and a patch falls back to them when
// nothing cheaper meets the tolerance.
#pragma once

#include <hrad/core/radiosity_texture.h>
#include <hrad/core/render.h>
#include <hrad/core/scene.h>
#include <hrad/core/solution.h>

#include <nlohmann/json.hpp>

#include <cstddef>
#include <functional>
#include <optional>
#include <string_view>
#include <vector>

namespace hrad {

enum class DisplayMode { Vertex, Texture, HigherOrder };
std::string_view displayModeName(DisplayMode m);

/// One way to show one patch.
struct DisplayCandidate {
    DisplayMode mode = DisplayMode::Vertex;
    std::size_t triangles = 0;
    std::size_t texels = 0;
    std::size_t nodes = 0;  ///< higher order: the cells' nodes
    double cost = 0.0;      ///< triangles + texelCost * (texels + nodes)
    double error = 0.0;  ///< relative, as above
    int level = -1;      ///< texture: the texel size is texelSize * 2^level;
                         ///< higher order: the index of its HigherOrderDisplay
};

/// One higher-order display of a basis's own field (VTK Lagrange cells of
/// degree = basis order; lagrange_field.h): its radiance B / pi at (patch,
/// u, v) and, per patch, its cells' triangles and nodes (no triangles: not
/// offered for that patch). Its error is measured as the other
/// candidates', at the same points against the solution shown.
struct HigherOrderDisplay {
    PatchFieldFn radiance;
    std::vector<std::size_t> triangles;
    std::vector<std::size_t> nodes;
};

struct DisplayChoiceOptions {
    double tolerance = 0.02;   ///< largest relative error a cheaper mode may have
    double texelCost = 0.125;  ///< cost of one texel, in triangles
    /// Texel sizes tried for a texture: atlas.texelSize * 2^k, k < levels
    /// (fewer where a chart reaches 2 x 2 texels).
    int levels = 10;
};

/// The modes chosen for every patch and the textures they need.
struct DisplayPlan {
    std::vector<DisplayCandidate> chosen;  ///< per patch
    /// Atlases at texel size atlas.texelSize * 2^k (one per level, empty
    /// where no patch uses it), for the patches shown as textures.
    std::vector<TextureAtlas> levels;
    double texelCost = 0.125;
    /// The higher-order displays the choice was given, for shade().
    std::vector<HigherOrderDisplay> higherOrder;

    double cost() const;
    std::size_t triangles() const;
    std::size_t texels() const;
    std::size_t nodes() const;
    std::size_t count(DisplayMode m) const;
    /// Shading for render(): each patch by its mode; `vertexShade` for
    /// vertex colours, the texture's bicubic reconstruction, the basis's
    /// field for higher-order cells. Must not outlive the plan or the scene.
    ShadeFn shade(const Scene& scene, ShadeFn vertexShade) const;
    /// {patches {vertex, texture, higher_order}, triangles, texels, nodes, cost,
    /// texel_cost, max_error, and per patch: modes (names), texture_levels
    /// and higher_order_displays (the index, -1 for another mode), errors,
    /// costs}.
    nlohmann::json toJson() const;
};

/// The radiance B / pi of a solution at (patch, u, v): `field`'s mean value
/// interpolation of vertex values (smooth) or element values (flat). Outside
/// the patch's polygon (a chart's corners and gutter) the value at the
/// nearest point c is continued linearly, 2 f(c) - f(2c - uv) (the mirror
/// point clamped to the polygon), so a linear field is reproduced there
/// too. `scene` and `field` must outlive it.
PatchFieldFn solutionRadiance(const Scene& scene, const SolutionField& field, bool smooth);
/// The radiance B / pi of any radiosity given inside the patches: `inside`
/// (radiosity at patch and uv, called for uv in the patch's polygon only),
/// continued outside as solutionRadiance's. `scene` must outlive it.
PatchFieldFn patchRadiance(const Scene& scene, std::function<Color(int, Vec2)> inside);

/// Triangles of each patch's elements in `shown` (k - 2 per k-gon).
std::vector<std::size_t> trianglesPerPatch(const Scene& scene, const MeshSolution& shown);

/// Every patch with vertex colours: the cost of showing `shown` as it is.
DisplayPlan vertexDisplay(const Scene& scene, const MeshSolution& shown, double texelCost);
/// Every patch as a texture at the atlas's texel size (one level), its
/// error measured as for the choice.
/// `textureField`, where given, is what the textures sample (for example a
/// Galerkin basis's own field); they are judged against `field` all the same.
DisplayPlan textureDisplay(const Scene& scene, const MeshSolution& shown, const PatchFieldFn& field,
                           const TextureAtlasOptions& atlas, double texelCost,
                           const PatchFieldFn& textureField = {});
/// Every patch as `higherOrder`'s cells where it offers them (vertex colours
/// where it does not), each patch's error measured as for the choice: the
/// higher-order display at a budget the caller picks (a cut of the trees).
/// Throws Error for a display whose per-patch costs do not match the scene.
DisplayPlan higherOrderDisplay(const Scene& scene, const MeshSolution& shown,
                               const PatchFieldFn& field, HigherOrderDisplay higherOrder,
                               double texelCost);
/// Each patch in the cheapest mode whose error is within the tolerance:
/// textures at every level, vertex colours, and each of `higherOrder`'s
/// displays where it offers one. Throws Error naming the option for a bad
/// tolerance or cost. `textureField` as for textureDisplay.
DisplayPlan chooseDisplayModes(const Scene& scene, const MeshSolution& shown,
                               const PatchFieldFn& field, const TextureAtlasOptions& atlas,
                               const DisplayChoiceOptions& options,
                               std::vector<HigherOrderDisplay> higherOrder = {},
                               const PatchFieldFn& textureField = {});

}  // namespace hrad
