// Scene description files (TOML): meshes, material overrides, camera, options.
//
//   [[mesh]]                    # one or more
//   file = "room.obj"           # relative to the scene file: .obj, .mgf, .ply, ...
//   [materials.white]           # override or add a material by name
//   reflectance = [0.7, 0.7, 0.7]
//   emission = [0, 0, 0]        # radiance, like MTL Ke
//   [camera]
//   position = [278, 273, -800]
//   target = [278, 273, 0]
//   up = [0, 1, 0]
//   fov = 39.3                  # vertical, degrees
//   resolution = [512, 512]
//   [options]                   # any `hrad solve` option by its long name
//   method = "uniform"
//   max-edge = 50.0
//   mgf-divisions = 5           # read before the meshes: MGF sph, cyl, cone,
//                               # ring, torus divisions per quarter circle
#pragma once

#include <hrad/core/obj_loader.h>
#include <hrad/core/scene.h>

#include <filesystem>
#include <map>
#include <optional>
#include <string>

namespace hrad {

struct SceneSource {
    Scene scene;
    /// The [options] table as strings, keyed by long option name; the CLI
    /// applies them where the command line does not give the option.
    std::map<std::string, std::string> options;
    /// The line of each [options] key in the scene file, for its errors.
    std::map<std::string, int> optionLines;
};

/// How mesh files are read, where the command line sets it.
struct SceneLoadOptions {
    /// MGF curved primitives: divisions per quarter circle (MgfOptions);
    /// unset: the scene file's [options] mgf-divisions, else MgfOptions'
    /// default.
    std::optional<int> mgfDivisions;
    /// MGF reflectances of 1 or more read as this value (MgfOptions::
    /// clampReflectance); unset: the scene file's [options]
    /// mgf-clamp-reflectance, else refused.
    std::optional<double> mgfClampReflectance;
    /// Two-sided surfaces as two one-sided patches back to back
    /// (splitTwoSidedSurfaces), which every method solves; false keeps the
    /// scene as declared (`hrad info`, `hrad convert`).
    bool splitSides = true;
};

/// Load a scene from a name: a built-in scene name, an .obj, .mgf or Assimp
/// (.ply, ...) file, or a .toml scene file. Checked (validateScene), then
/// its two-sided surfaces split unless `load.splitSides` is false.
SceneSource loadSceneSource(const std::string& nameOrPath, const SceneLoadOptions& load = {});

SceneSource loadSceneFile(const std::filesystem::path& path, const SceneLoadOptions& load = {});

/// Read one mesh file (.obj, .mgf or an Assimp format, by its extension) into
/// `scene`.
/// OBJ files follow `obj` (where their material libraries may lie).
void loadMeshFile(const std::filesystem::path& path, Scene& scene,
                  const SceneLoadOptions& load = {}, const ObjOptions& obj = {});

}  // namespace hrad
