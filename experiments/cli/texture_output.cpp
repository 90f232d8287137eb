#include "texture_output.h"

#include "option_fields.h"

#include <hrad/core/error.h>
#include <hrad/core/textured_export.h>
#include <hrad/core/tone_map.h>

namespace hrad::cli {

void addTextureOptions(CLI::App& app, TextureOutputOptions& o) {
    const std::string og = "Output";
    app.add_option("--display", o.display,
                   "How image.png shows each patch: vertex (the --render reconstruction on the "
                   "solution's mesh), texture (a radiosity texture of each patch at --texel-size, "
                   "bicubic reconstruction after Bastos et al. 1997), higher-order (a Galerkin "
                   "basis's own field on its Lagrange cells at --higher-order-depth; needs a "
                   "non-constant --basis), auto (per patch the mode of lowest cost, triangles + "
                   "--texel-cost per texel, within --display-tolerance); stats.json display "
                   "{...} holds modes and cost")
        ->check(CLI::IsMember({"vertex", "texture", "higher-order", "auto"}))
        ->capture_default_str()
        ->group(og);
    app.add_option("--higher-order-depth", o.higherOrderDepth,
                   "--display higher-order: the cut of the element trees whose cells are "
                   "shown, -1 = the leaves (mesh_ho.vtu), d >= 0 = each leaf deeper than d "
                   "replaced by its ancestor at depth d, carrying the leaves' field projected "
                   "on the basis (the rendering budget: fewer, cheaper cells as d falls)")
        ->check(CLI::Range(-1, 64))
        ->capture_default_str()
        ->group(og);
    app.add_flag("--textures", o.textures,
                 "Write textured/: the radiosity textures as atlas pages (page_N.exr linear "
                 "radiance, page_N.png tone-mapped as image.png), scene.obj + scene.mtl "
                 "(map_Kd) and scene.gltf + scene.bin (unlit base colour, KHR_materials_unlit)")
        ->group(og);
    app.add_option("--texture-source", o.textureSource,
                   "What the radiosity textures sample: render (the --render reconstruction: "
                   "vertex values on the solution's mesh, or element values with flat) or basis "
                   "(a non-constant --basis's own polynomial on the leaves, mesh_ho.vtu's "
                   "cells); every display mode is still judged against the --render solution")
        ->check(CLI::IsMember({"render", "basis"}))
        ->capture_default_str()
        ->group(og);
    app.add_option("--texel-size", o.atlas.texelSize,
                   "Texel spacing of the radiosity textures, a fraction of the scene diameter "
                   "(0.0025: about 230 texels along a Cornell box wall); every patch gets at "
                   "least 2 x 2 texels")
        ->check(finiteNumber(0, 1, true))
        ->capture_default_str()
        ->group(og);
    app.add_option("--texture-gutter", o.atlas.gutter,
                   "Texels around each patch's chart, filled by extrapolating the patch's "
                   "values: 1 for bicubic filtering, more against bleeding under a viewer's "
                   "bilinear filtering and mipmaps")
        ->check(CLI::Range(1, 64))
        ->capture_default_str()
        ->group(og);
    app.add_option("--texture-page", o.atlas.pageSize,
                   "Width and largest height of an atlas page, in texels")
        ->check(CLI::Range(16, 16384))
        ->capture_default_str()
        ->group(og);
    app.add_option("--display-tolerance", o.choice.tolerance,
                   "--display auto: largest error of a patch's display against the solution "
                   "shown, as a fraction of the patch's mean luminance (max over element "
                   "corners and centroids)")
        ->check(nonNegativeNumber())
        ->capture_default_str()
        ->group(og);
    app.add_option("--texel-cost", o.choice.texelCost,
                   "Rendering cost of one texel, and of one node of a higher-order cell, in "
                   "triangles (default 1/8: 3 bytes of an RGB8 texel against about 24 of a "
                   "triangle in an indexed mesh with float positions and colours)")
        ->check(nonNegativeNumber())
        ->capture_default_str()
        ->group(og);
}

TextureOutput::TextureOutput(const Scene& scene, const MeshSolution& shown,
                             const SolutionField& field, bool smooth,
                             const TextureOutputOptions& options,
                             const std::vector<const LagrangeMesh*>& higherOrder)
    : scene_(scene), options_(options) {
    checkTextureAtlasOptions(options.atlas);
    const PatchFieldFn radiance = solutionRadiance(scene, field, smooth);
    // --texture-source basis: the textures sample the leaves' polynomials
    // (`hrad solve` refuses it before the solve where nothing is textured).
    PatchFieldFn textured;
    if (options.textureSource == "basis") {
        if (higherOrder.empty() || !higherOrder.front() || higherOrder.front()->cellCount() == 0)
            throw Error("--texture-source basis: the solution has no basis field (a non-constant "
                        "--basis of --method hierarchical or hierarchical-dm)");
        const LagrangeField& f =
            *higherOrder_.emplace_back(std::make_unique<LagrangeField>(scene, *higherOrder.front()));
        textured = patchRadiance(scene, [&f](int patch, Vec2 uv) {
            return f.radiosity(patch, uv).value_or(Color(0.0));
        });
    }
    const PatchFieldFn& sampled = textured ? textured : radiance;
    if (options.display == "texture")
        plan_ = textureDisplay(scene, shown, radiance, options.atlas, options.choice.texelCost,
                               textured);
    else if (options.display == "higher-order") {
        // higherOrder: the leaves first, then the cuts at depth 0, 1, ...
        const int d = options.higherOrderDepth;
        const LagrangeMesh* m = nullptr;
        if (!higherOrder.empty())
            m = d < 0 || std::size_t(d) + 1 >= higherOrder.size() ? higherOrder.front()
                                                                  : higherOrder[std::size_t(d) + 1];
        if (!m || m->cellCount() == 0)
            throw Error("--display higher-order: the solution has no higher-order cells (a "
                        "non-constant --basis of --method hierarchical or hierarchical-dm)");
        shownCut_ = m == higherOrder.front() ? -1 : d;
        plan_ = higherOrderDisplay(scene, shown, radiance, higherOrderField(*m),
                                   options.choice.texelCost);
    }
    else if (options.display == "auto") {
        std::vector<HigherOrderDisplay> ho;
        for (const LagrangeMesh* m : higherOrder)
            if (m && m->cellCount() > 0) ho.push_back(higherOrderField(*m));
        plan_ = chooseDisplayModes(scene, shown, radiance, options.atlas, options.choice,
                                   std::move(ho), textured);
    }
    else
        plan_ = vertexDisplay(scene, shown, options.choice.texelCost);
    if (options.textures) {
        // The plan's finest level is the exported atlas, where it kept it.
        const bool baked = !plan_->levels.empty() && !plan_->levels.front().charts.empty();
        atlas_ = baked ? plan_->levels.front() : bakeTextureAtlas(scene, sampled, options.atlas);
    }
}

HigherOrderDisplay TextureOutput::higherOrderField(const LagrangeMesh& m) {
    const LagrangeField& f = *higherOrder_.emplace_back(std::make_unique<LagrangeField>(scene_, m));
    HigherOrderDisplay d;
    d.radiance = [&f](int patch, Vec2 uv) {
        return f.radiosity(patch, uv).value_or(Color(0.0)) * kInvPi;
    };
    for (std::size_t p = 0; p < scene_.patches.size(); ++p) {
        d.triangles.push_back(f.triangles(int(p)));
        d.nodes.push_back(f.nodes(int(p)));
    }
    return d;
}

ShadeFn TextureOutput::shade(ShadeFn vertexShade) const {
    if (options_.display == "vertex") return vertexShade;
    return plan_->shade(scene_, std::move(vertexShade));
}

void TextureOutput::write(OutputDir& out, const ToneMapping& tm) const {
    if (!atlas_) return;
    std::vector<std::string> pngs;
    for (std::size_t k = 0; k < atlas_->pages.size(); ++k) {
        pngs.push_back(fmt::format("page_{}.png", k));
        writePng(out.file("textured/" + pngs.back()), atlas_->pages[k], tm);
        writeExr(out.file(fmt::format("textured/page_{}.exr", k)), atlas_->pages[k],
                 {{"hrad:units", "radiance (linear RGB, B/pi)"},
                  {"hrad:texelSize", fmt::format("{}", options_.atlas.texelSize)}});
    }
    writeTexturedObj(out.file("textured/scene.obj"), out.file("textured/scene.mtl"), scene_,
                     *atlas_, pngs);
    writeTexturedGltf(out.file("textured/scene.gltf"), out.file("textured/scene.bin"), scene_,
                      *atlas_, pngs);
}

nlohmann::json TextureOutput::displayJson() const {
    nlohmann::json j = plan_->toJson();
    j["mode"] = options_.display;
    j["cost_model"] =
        "triangles + texel_cost * (texels + nodes); a Lagrange cell: its own triangles (1 or "
        "2) and nodes";
    if (options_.display == "auto") j["tolerance"] = options_.choice.tolerance;
    if (options_.display == "higher-order") {
        j["higher_order_depth"] = options_.higherOrderDepth;
        j["higher_order_cut"] = shownCut_;  // -1: the leaves (no leaf below the depth asked)
    }
    if (options_.display == "texture" || options_.display == "auto") {
        j["texel_size"] = options_.atlas.texelSize;
        j["texture_gutter"] = options_.atlas.gutter;
        j["texture_source"] = options_.textureSource;
    }
    return j;
}

nlohmann::json TextureOutput::texturesJson() const {
    if (!atlas_) return nullptr;
    nlohmann::json heights = nlohmann::json::array();
    for (const Image& p : atlas_->pages) heights.push_back(p.height);
    return {{"folder", "textured"},
            {"pages", atlas_->pages.size()},
            {"page_width", options_.atlas.pageSize},
            {"page_heights", heights},
            {"texels", atlas_->texels()},
            {"texel_size", options_.atlas.texelSize},
            {"texel_size_absolute", options_.atlas.texelSize * scene_.diameter()},
            {"gutter", options_.atlas.gutter},
            {"source", options_.textureSource},
            {"files",
             {"scene.obj", "scene.mtl", "scene.gltf", "scene.bin", "page_N.png", "page_N.exr"}}};
}

double TextureOutput::automaticExposure() const {
    if (!atlas_) return 1.0;
    Image all;
    for (const Image& p : atlas_->pages) {
        all.width = p.width;
        all.height += p.height;
        all.pixels.insert(all.pixels.end(), p.pixels.begin(), p.pixels.end());
    }
    return hrad::automaticExposure(all);
}

}  // namespace hrad::cli
