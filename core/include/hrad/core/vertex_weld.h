// Welding of coincident points and the search for points lying inside
// edges: one definition for the uniform meshes, the hierarchy's leaf mesh,
// the discontinuity topology and the input checks.
#pragma once

#include <hrad/core/math.h>

#include <cstdint>
#include <unordered_map>
#include <vector>

namespace hrad {

/// Welds points closer than `tol` (Euclidean, absolute) into one vertex.
/// Points of different groups never weld (pass a smoothing group, see
/// smoothingGroups(), to keep creases and the edges of emitters sharp).
///
/// A hash grid of cells of side 4 tol (1 for tol = 0, which welds exactly
/// coincident points only), anchored at `origin` so that cell
/// coordinates stay small for scenes far from the world origin; a point is
/// compared with the points of the 27 cells around it. Of several points
/// within `tol`, the one added first is returned, so the result does not
/// depend on the grid.
class VertexWelder {
  public:
    explicit VertexWelder(double tol, Vec3 origin = Vec3(0.0));

    /// The id of the first point added within `tol` of `p` in `group`, or a
    /// new id (the number of points so far) if there is none.
    std::uint32_t weld(Vec3 p, int group = 0);

    const std::vector<Vec3>& points() const { return points_; }
    const std::vector<int>& groups() const { return groups_; }
    std::size_t size() const { return points_.size(); }
    /// Moves the welded points out; the welder is empty afterwards.
    std::vector<Vec3> takePoints();

  private:
    struct Key {
        std::int64_t x, y, z;
        int group;
        bool operator==(const Key&) const = default;
    };
    struct KeyHash {
        std::size_t operator()(const Key& k) const;
    };
    Key key(Vec3 p, int group) const;

    Vec3 origin_;
    double tol_, cell_;
    std::vector<Vec3> points_;
    std::vector<int> groups_;
    static constexpr std::uint32_t kNone = 0xFFFFFFFFu;
    std::unordered_map<Key, std::uint32_t, KeyHash> head_;  ///< newest point of each cell
    std::vector<std::uint32_t> next_;                       ///< the next older point of its cell
};

/// A point lying inside an edge: on the segment within `tol` and farther
/// than `tol` from both of its ends.
struct PointOnEdge {
    std::uint32_t edge;  ///< index into the edge lists
    double t;            ///< position along the edge, a + t (b - a), in (0, 1)
    std::uint32_t point;
};

/// Every point of `points` lying inside an edge (`edgeA[i]`, `edgeB[i]`
/// index `points`) of its own group (`group[p]`, one per point; an edge's
/// group is that of its first end), sorted by edge and then by t. An edge
/// never reports its own ends. This is what makes a mesh's T-vertices and an
/// input's T-junctions.
///
/// Edges are filed in a multi-level grid: an edge of length L goes, at the
/// level whose cells are at least L wide, into the (at most eight) cells its
/// box touches; a point then looks in one cell per level. The cost is near
/// linear in points and edges whatever the spread of edge lengths.
std::vector<PointOnEdge> findPointsOnEdges(const std::vector<Vec3>& points,
                                           const std::vector<int>& group,
                                           const std::vector<std::uint32_t>& edgeA,
                                           const std::vector<std::uint32_t>& edgeB, Vec3 origin,
                                           double tol);

}  // namespace hrad
