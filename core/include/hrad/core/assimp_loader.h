// Mesh formats read through the Open Asset Import Library (Assimp): PLY
// (ASCII and binary) and the other polygon formats listed by
// assimpExtensions(). OBJ and MGF keep their own readers (file:line errors,
// MTL and MGF materials); these formats go through the same polygon intake
// (polygon_input) and so the same checks and splits.
//
// What becomes of each format's materials:
//   - a named material: diffuse colour -> reflectance, emissive colour ->
//     emission, Assimp's two-sided flag -> two-sided; every other property
//     (specular, textures, transparency, PBR parameters) is dropped;
//   - faces with vertex colours (PLY, OFF, ...): the mean colour of the
//     face's vertices, read as 8 bits per channel c, gives the reflectance
//     (c + 0.5) / 256, the centre of its 8-bit interval, so white stays below
//     1; faces of one colour share a material "color_RRGGBB" (one-sided);
//   - faces with neither (Assimp's default material, as for STL or plain
//     PLY): the material "default" (reflectance 0.5, one-sided), as the OBJ
//     reader gives faces without 'usemtl', with a warning.
// Emitters can then be set by a scene file's [materials.NAME]. Points and
// lines are skipped with a warning. Node transforms are applied; meshes keep
// their names as groups. Assimp stores coordinates as float (ai_real), so
// double-precision vertices are rounded to 24 bits, and reports no line
// numbers, so errors name the file (and the mesh and face where there is one).
#pragma once

#include <hrad/core/obj_loader.h>
#include <hrad/core/scene.h>

#include <filesystem>
#include <span>

namespace hrad {

/// The extensions (lower case, with the dot) loaded through Assimp.
std::span<const char* const> assimpExtensions();

/// Whether `path` has one of assimpExtensions() (case-insensitive).
bool isAssimpPath(const std::filesystem::path& path);

/// Append the polygons and materials of `path` to `scene`. Uses the
/// planarity and area tolerances of `opts`. Throws InputError naming the file
/// for unreadable, empty or invalid input.
void loadAssimp(const std::filesystem::path& path, Scene& scene, const ObjOptions& opts = {});

}  // namespace hrad
