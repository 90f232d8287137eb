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
    /// `mtllib` files must lie in the OBJ file's own folder or, when this is
    /// set, in this one (after resolving ".." and symlinks). A scene file
    /// sets its own folder.
    std::filesystem::path mtlRoot;
    /// Follow `mtllib` paths wherever they point (a scene file's
    /// `mtllib_anywhere = true`).
    bool mtlAnywhere = false;
};

/// Input limits, each refused with a message that names it.
/// A polygon with more vertices is refused: every oracle, clip and wedge
/// trace is linear in the vertex count, and the loader's checks quadratic.
inline constexpr std::size_t kMaxPolygonVertices = 4096;
/// A longer line is refused (the longest face is far shorter).
inline constexpr std::size_t kMaxLineBytes = 1 << 20;
/// Vertex coordinates beyond this are refused, and scenes smaller than
/// kMinSceneDiameter: within the range, products of areas and squared
/// distances stay far inside double precision, so a scene gives the same
/// result in any unit (tests/hierarchy ExtremeUnitsKeepTheShadows).
inline constexpr double kMaxCoordinate = 1e30;
inline constexpr double kMinSceneDiameter = 1e-30;
/// A larger OBJ or MTL file is refused.
inline constexpr std::size_t kMaxInputFileBytes = std::size_t(4) << 30;

/// Throws InputError unless `path` names a readable regular file: "not
/// found", "symlink loop", "is a directory", "is not a regular file".
void requireRegularFile(const std::filesystem::path& path, const std::string& what);

/// The text of a file, refused within its first 64 KiB if it holds binary
/// data (a NUL byte) and past kMaxInputFileBytes.
std::string readTextFile(const std::filesystem::path& path, const std::string& what);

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
