// The common currency of all methods: leaf elements as convex polygons with
// their radiosity. Output (mesh.vtp), rendering and `hrad compare` read only
// this, whichever method produced it.
#pragma once

#include <hrad/core/math.h>
#include <hrad/core/scene.h>
#include <hrad/core/vtk_io.h>

#include <nlohmann/json.hpp>

#include <cstdint>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace hrad {

/// How far a solve converged, as the command line's summary prints it;
/// NaN where a method has no such figure. `MeshSolution::stats` holds the
/// same numbers under each method's own keys.
struct Convergence {
    static constexpr double kNone = std::numeric_limits<double>::quiet_NaN();
    /// Relative residual of the last solve (progressive: the unshot power
    /// fraction).
    double residual = kNone;
    double unshotFraction = kNone;     ///< progressive: unshot power / emitted power
    double relativeImbalance = kNone;  ///< energy balance of the solution
};

struct MeshSolution {
    std::string method;  ///< "uniform", "progressive", "hierarchical", ...

    // Leaf elements: convex planar polygons over shared vertices.
    std::vector<Vec3> vertices;
    std::vector<std::uint32_t> cornerOffset{0};  ///< element e: corners[off[e], off[e+1])
    std::vector<std::uint32_t> corners;
    std::vector<int> patch;  ///< owning patch per element
    std::vector<int> level;  ///< depth in its patch's element tree (0 for uniform)
    std::vector<double> area;
    std::vector<Color> radiosity;  ///< per element (exitance)
    /// Per vertex, area-weighted average of incident elements; filled by
    /// reconstructVertexRadiosity() if the method does not do better.
    std::vector<Color> vertexRadiosity;
    /// Method-specific per-element arrays (radiosity_lower, links_gathered, ...).
    std::vector<DataArray> extraCellData;
    /// Counts, timings, parameters of the run; merged into stats.json.
    nlohmann::json stats = nlohmann::json::object();
    /// The convergence figures of `stats`, typed, for code that reads them.
    Convergence convergence;

    std::size_t size() const { return patch.size(); }
    std::vector<Vec3> polygon(std::size_t e) const;
    void addElement(std::span<const std::uint32_t> cornerIds, int patchId, int lvl, Color b);
    /// Weld vertices closer than `tol` (absolute) so that vertex values have no
    /// cracks; with `vertexGroup`, only vertices of equal group are welded
    /// (smoothingGroups() of uniform_mesh.h, per vertex).
    void weldVertices(double tol, std::span<const int> vertexGroup = {});
    void reconstructVertexRadiosity();
};

/// Point queries on a MeshSolution: the element containing a surface point
/// and its value, flat or interpolated from vertex values (mean value
/// coordinates, Floater 2003, which are smooth inside any convex element).
class SolutionField {
  public:
    SolutionField(const Scene& scene, const MeshSolution& sol);
    ~SolutionField();
    /// Element of patch `patch` containing `p`, or the nearest one; -1 if the patch has none.
    int locate(int patch, Vec3 p) const;
    Color flat(int patch, Vec3 p) const;
    Color smooth(int patch, Vec3 p) const;

  private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

/// Mean value interpolation (Floater 2003) of vertex `values` at `q` inside
/// the convex polygon `poly` (either orientation): exact at vertices, linear
/// along edges, reproduces linear functions.
Color meanValueInterpolate(std::span<const Vec2> poly, std::span<const Color> values, Vec2 q);

/// mesh.vtp content: leaf polygons, cell data radiosity, emission,
/// reflectance, patch_id, side (1 on the back of a two-sided surface, else
/// 0), level, area, object_id (index into Scene::groups, -1 for
/// none), the string array object (the object path) and every extra array;
/// point data radiosity.
PolyData toPolyData(const Scene& scene, const MeshSolution& sol);

}  // namespace hrad
