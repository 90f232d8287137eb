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
    /// Refuse polygons whose edges cross or touch. Off for readers whose
    /// faces cut holes in through seam edges (MGF), which touch by design.
    bool refuseSelfIntersection = true;
};

/// What the polygons of one file had to be split for, so that each kind is
/// reported once per file.
struct PolygonSplitLog {
    bool warnedNonPlanar = false;
    int concaveCount = 0;  ///< planar concave polygons split into triangles
    int concaveLine = 0;   ///< the line of the first
};

/// Add `poly` (distinct consecutive vertices, at least 3) to `scene`: convex
/// planar polygons as one patch, concave or non-planar ones (also polygons
/// with holes cut in through seam edges) as triangles of the original
/// vertices. Throws InputError(file, line, ...) for overflowing or degenerate
/// polygons; `where` is appended to those messages (an include chain).
/// `split` keeps the non-planarity warning to one per file and counts the
/// concave polygons for warnConcaveSplits.
void addInputPolygon(Scene& scene, const std::vector<Vec3>& poly, int material, int group,
                     const std::string& file, int line, int fileIndex,
                     const PolygonInputOptions& opts, PolygonSplitLog& split,
                     const std::string& where = "");

/// One warning for the concave polygons of `file` that were split, if any.
void warnConcaveSplits(Scene& scene, const std::string& file, const PolygonSplitLog& split);

/// Log a warning and keep it in scene.warnings.
void warnInput(Scene& scene, const std::string& msg);

}  // namespace hrad
