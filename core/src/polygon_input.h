// Turning one input polygon (an OBJ or MGF face) into patches: the checks and
// the split of concave or non-planar polygons that every scene reader shares.
#pragma once

#include <hrad/core/scene.h>

#include <string>
#include <vector>

namespace hrad {

struct PolygonInputOptions {
    double planarityTolerance = 1e-4;  ///< as ObjOptions::planarityTolerance
    double minRelativeArea = 1e-10;    ///< as ObjOptions::minRelativeArea
};

/// Add `poly` (distinct consecutive vertices, at least 3) to `scene`: convex
/// planar polygons as one patch, concave or non-planar ones (also polygons
/// with holes cut in through seam edges) as triangles of the original
/// vertices. Throws InputError(file, line, ...) for overflowing or degenerate
/// polygons; `where` is appended to those messages (an include chain).
/// `warnedSplit` keeps the non-planarity warning to one per file.
void addInputPolygon(Scene& scene, const std::vector<Vec3>& poly, int material, int group,
                     const std::string& file, int line, int fileIndex,
                     const PolygonInputOptions& opts, bool& warnedSplit,
                     const std::string& where = "");

/// Log a warning and keep it in scene.warnings.
void warnInput(Scene& scene, const std::string& msg);

}  // namespace hrad
