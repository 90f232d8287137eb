// Wavefront OBJ + MTL input with line-precise diagnostics.
#pragma once

#include <hrad/core/scene.h>

#include <filesystem>
#include <string>
#include <string_view>

namespace hrad {

struct ObjOptions {
    /// A polygon whose vertices stray from its best-fit plane by more than
    /// this fraction of its diameter is split into triangles with a warning.
    double planarityTolerance = 1e-4;
    /// A polygon whose area is below this fraction of its diameter squared is
    /// rejected as degenerate.
    double minRelativeArea = 1e-10;
};

/// Read an OBJ file and the MTL libraries it names into `scene`, appending.
/// Throws InputError naming file and line on any problem.
void loadObj(const std::filesystem::path& path, Scene& scene, const ObjOptions& opts = {});

/// Parse OBJ text; `name` is used in messages and `dir` to find MTL files.
void parseObj(std::string_view text, const std::string& name, const std::filesystem::path& dir,
              Scene& scene, const ObjOptions& opts = {});

/// Parse MTL text into `scene.materials` (appending; names must be unique).
void parseMtl(std::string_view text, const std::string& name, Scene& scene);

/// Check a loaded scene as a whole: non-empty, finite, sane materials.
/// Warns (through the log and scene.warnings) when nothing emits.
void validateScene(Scene& scene);

}  // namespace hrad
