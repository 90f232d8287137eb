// Scenes compiled into the library, addressable by name from the CLI.
#pragma once

#include <hrad/core/scene.h>

#include <string>
#include <vector>

namespace hrad {

/// Names accepted by builtinScene(): "cornell" (the published Cornell box,
/// mm, light in a hole in the ceiling), "furnace" (closed unit cube, every
/// face emitting and reflecting 0.5).
std::vector<std::string> builtinSceneNames();
bool isBuiltinScene(const std::string& name);
Scene builtinScene(const std::string& name);

/// A closed axis-aligned cube of side `size`, normals inward, every face
/// emitting radiance `emission` and reflecting `rho`: the furnace test scene,
/// whose exact answer is B = pi * emission / (1 - rho) everywhere.
Scene furnaceScene(double size = 1.0, Color rho = Color(0.5), Color emission = Color(1.0 / kPi));

}  // namespace hrad
