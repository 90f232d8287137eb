// Scene description files (TOML): meshes, material overrides, camera, options.
//
//   [[mesh]]                    # one or more
//   file = "room.obj"           # relative to the scene file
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
#pragma once

#include <hrad/core/scene.h>

#include <filesystem>
#include <map>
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

/// Load a scene from a name: a built-in scene name, an .obj file, or a
/// .toml scene file.
SceneSource loadSceneSource(const std::string& nameOrPath);

SceneSource loadSceneFile(const std::filesystem::path& path);

}  // namespace hrad
