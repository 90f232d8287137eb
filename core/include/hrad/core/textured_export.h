// The scene's patches with their radiosity textures, for other programs:
// Wavefront OBJ + MTL (map_Kd) and glTF 2.0 with an unlit base colour
// (KHR_materials_unlit), both naming PNG pages written beside them.
#pragma once

#include <hrad/core/radiosity_texture.h>
#include <hrad/core/scene.h>

#include <filesystem>
#include <span>
#include <string>

namespace hrad {

/// Texture coordinates of uv (the patch's frame) in the chart's page, glTF's
/// convention: (0, 0) the top-left corner of the page, v downwards. OBJ's v
/// is 1 minus this one.
Vec2 atlasTexCoord(const TextureAtlas& atlas, const TextureChart& chart, Vec2 uv);

/// `obj` with one polygon per patch (its corners, texture coordinates into
/// its chart, the patch's normal) and `mtl` beside it: one material per scene
/// material and page, named MATERIAL@pageN, with the scene's Kd and Ke (so
/// hrad reads the file back as the same scene) and map_Kd naming
/// `pageFiles[N]` (relative to the MTL). Faces are grouped by their scene
/// object (`g`). The texture holds the lit colour, so a viewer should show
/// it unlit (`illum 0` is set; viewers that multiply map_Kd by Kd darken it
/// by the reflectance: the glTF has no such ambiguity).
void writeTexturedObj(const std::filesystem::path& obj, const std::filesystem::path& mtl,
                      const Scene& scene, const TextureAtlas& atlas,
                      std::span<const std::string> pageFiles);

/// glTF 2.0: `gltf` (JSON) and `bin` beside it (float positions, normals,
/// TEXCOORD_0, uint32 indices of each patch's fan of triangles), one
/// primitive and one material per page; each material is unlit
/// (KHR_materials_unlit) with the page `pageFiles[N]` (relative to the
/// .gltf) as its base colour texture, sampled linearly and clamped to the
/// edge, so a web viewer shows the radiosity as the PNG pages hold it. The
/// scene's units are kept (glTF means metres: the Cornell box in mm is 1000
/// times too big for a viewer that cares).
void writeTexturedGltf(const std::filesystem::path& gltf, const std::filesystem::path& bin,
                       const Scene& scene, const TextureAtlas& atlas,
                       std::span<const std::string> pageFiles);

}  // namespace hrad
