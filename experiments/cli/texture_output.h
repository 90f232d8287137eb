// The texture side of `hrad solve`: --display (vertex colours, textures, or
// the choice per patch), the atlas options, and --textures (textured/ with
// the atlas pages, OBJ + MTL and glTF).
#pragma once

#include <hrad/core/display_mode.h>
#include <hrad/core/image.h>
#include <hrad/core/lagrange_field.h>
#include <hrad/core/output_dir.h>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace hrad::cli {

struct TextureOutputOptions {
    std::string display = "vertex";  ///< vertex, texture, higher-order or auto
    /// --display higher-order: the cut of the element trees shown, -1 = the
    /// leaves (mesh_ho.vtu), d >= 0 = every leaf below depth d replaced by
    /// its ancestor at depth d (the leaves where no leaf is that deep).
    int higherOrderDepth = -1;
    bool textures = false;           ///< write textured/
    /// What the textures sample: render (the --render reconstruction) or
    /// basis (a non-constant basis's own field on the leaves).
    std::string textureSource = "render";
    TextureAtlasOptions atlas;
    DisplayChoiceOptions choice;
};

/// --display, --textures, --texel-size, --texture-gutter, --texture-page,
/// --texture-source, --higher-order-depth, --display-tolerance, --texel-cost
/// in group "Output".
void addTextureOptions(CLI::App& app, TextureOutputOptions& o);

/// What the options ask for, made from the solution shown.
class TextureOutput {
  public:
    /// Nothing unless --display is not vertex or --textures is set; `field`
    /// must outlive this. Throws Error for bad option values.
    /// `higherOrder`: a basis's Lagrange cells (mesh_ho.vtu's and coarser
    /// cuts of the trees at depth 0, 1, ...), the higher-order candidates of
    /// --display auto and the cells of --display higher-order; the first,
    /// the leaves, is what --texture-source basis samples.
    TextureOutput(const Scene& scene, const MeshSolution& shown, const SolutionField& field,
                  bool smooth, const TextureOutputOptions& options,
                  const std::vector<const LagrangeMesh*>& higherOrder = {});
    /// The image's shading: `vertexShade` for --display vertex, else the
    /// plan's (textures with bicubic reconstruction, the basis's field on
    /// higher-order cells, where it chose them).
    ShadeFn shade(ShadeFn vertexShade) const;
    /// textured/page_N.exr (linear radiance), page_N.png (through `tm`, as
    /// image.png), scene.obj + scene.mtl, scene.gltf + scene.bin, if --textures.
    void write(OutputDir& out, const ToneMapping& tm) const;
    /// stats.json's display {mode, cost model, counts, cost} and textures
    /// {pages, texels, ...}.
    nlohmann::json displayJson() const;
    nlohmann::json texturesJson() const;
    /// The exposure at which the 99th luminance percentile of all pages is 0.9
    /// (for --exposure 0 when no image is rendered).
    double automaticExposure() const;

  private:
    /// `m`'s field (kept in higherOrder_) with its cells' cost per patch.
    HigherOrderDisplay higherOrderField(const LagrangeMesh& m);

    const Scene& scene_;
    TextureOutputOptions options_;
    std::vector<std::unique_ptr<LagrangeField>> higherOrder_;  ///< the plan's fields
    std::optional<DisplayPlan> plan_;
    std::optional<TextureAtlas> atlas_;  ///< the exported atlas, --textures
    int shownCut_ = -1;  ///< --display higher-order: the cut shown, -1 = the leaves
};

}  // namespace hrad::cli
