// Element trees of all patches (Hanrahan, Salzman and Aupperle 1991), in flat
// arrays indexed by element id instead of a pointer tree (docs/architecture.md, "Data
// layout"). Elements are created lazily by subdivide().
#pragma once

#include <hrad/core/math.h>
#include <hrad/core/scene.h>
#include <hrad/hierarchy/cluster_bvh.h>

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace hrad::hierarchy {

/// Every element is a convex polygon in its patch's 2D frame. Subdivision
/// rules, by the element's corner count:
///   - quads and triangles: four, by the regular split of core/subdivision.h
///     (bilinear quarters of a quad, edge midpoints of a triangle; adaptive
///     substructuring splits its elements by the same rule);
///   - other convex polygons: two, by the line through the centroid across
///     the polygon's longest extent.
/// Element ids are stable: children are appended; children of an element are
/// contiguous. Reach a patch's tree through root(p), not by assuming an id.
class ElementTree {
  public:
    explicit ElementTree(const Scene& scene);
    /// With cluster nodes over the patches (clusters.h): the nodes of `bvh`
    /// in breadth-first order, so that a cluster's two children (clusters or
    /// patch roots) are contiguous; node 0 is the root cluster when the scene
    /// has more than one patch. A patch root's parent() stays -1 (parent()
    /// walks within a patch); the cluster above it is clusterOf(patch).
    ElementTree(const Scene& scene, const ClusterBvh& bvh);

    int size() const { return int(patch_.size()); }
    int patchCount() const { return patchCount_; }
    /// The root element of patch `patch`'s tree.
    int root(int patch) const { return root_[patch]; }

    /// What a node is: a Surface element or a Cluster (Smits, Arvo and
    /// Greenberg 1994), a volume over several patches with no patch of its
    /// own (patch() is then -1). A cluster's area is its members' total, its
    /// centroid the centre of its box; it has no polygon. Solvers read
    /// a node's material and frame through accessors that ask the kind
    /// (HierarchyState::reflectance and the like), never rho[patch(e)].
    enum class Kind : std::uint8_t { Surface, Cluster };
    Kind kind(int e) const { return patch_[e] >= 0 ? Kind::Surface : Kind::Cluster; }
    /// The root cluster, or -1 without clusters.
    int rootCluster() const { return clusterCount_ ? 0 : -1; }
    int clusterCount() const { return clusterCount_; }
    /// The cluster whose child patch `p`'s root is (-1 without clusters).
    int clusterOf(int p) const { return clusterOf_.empty() ? -1 : clusterOf_[p]; }
    /// Of a cluster: its bounding box and its patches.
    Vec3 boxLo(int e) const { return boxLo_[e]; }
    Vec3 boxHi(int e) const { return boxHi_[e]; }
    std::span<const int> members(int e) const {
        return {memberOrder_.data() + memberBegin_[e],
                std::size_t(memberEnd_[e] - memberBegin_[e])};
    }
    /// The patch a surface node lies on.
    int patch(int e) const { return patch_[e]; }
    int parent(int e) const { return parent_[e]; }
    int firstChild(int e) const { return firstChild_[e]; }
    int childCount(int e) const { return childCount_[e]; }
    bool isLeaf(int e) const { return childCount_[e] == 0; }
    int level(int e) const { return level_[e]; }
    double area(int e) const { return area_[e]; }
    Vec3 centroid(int e) const { return centroid_[e]; }
    /// A key that names the element by its patch and its path from the root,
    /// independent of the order elements were created in: the seed of every
    /// random number drawn for it, so results do not depend on thread count.
    std::uint64_t key(int e) const { return key_[e]; }

    /// Corners in the patch frame, counter-clockwise about the patch normal.
    std::span<const Vec2> polygon2d(int e) const {
        return {poly_.data() + polyOffset_[e], std::size_t(polyOffset_[e + 1] - polyOffset_[e])};
    }
    /// Corners in world space (`out` is overwritten).
    void polygon(int e, std::vector<Vec3>& out) const;
    std::vector<Vec3> polygon(int e) const;

    /// Split `e` by the rule of its shape; a no-op if it already has children.
    /// Returns the child count. Not thread-safe (appends to the arrays).
    int subdivide(int e);

    /// Split leaf `e` in two by the line dot(normal, x) = offset of its patch
    /// frame, if the line crosses its interior: each side must reach more than
    /// the length tolerance from the line and keep more than `minArea`.
    /// Returns 2 on a split, 0 otherwise. Not thread-safe.
    int splitByLine(int e, Vec2 normal, double offset, double minArea = 0.0);

    /// A 2D BSP of patch `p`'s tree by segments in its frame (Lischinski,
    /// Tampieri and Greenberg 1993): every leaf that a segment's interior
    /// crosses is split by segments' supporting lines until no leaf of the
    /// patch has a segment passing through its interior. Inside each such
    /// leaf the cuts form an autopartition whose lines are chosen for
    /// balance (Naylor 1993), not taken in the given order, so the depth
    /// grows as the logarithm of the segments crossing a leaf, not as their
    /// number; the given order (most significant first) breaks ties and
    /// is where the candidate lines of a node with many segments are
    /// sampled. Splits that would leave a child of at most `minArea` are
    /// skipped, and so are the splits of an element at kMaxSplitLevel
    /// (counted by bspDepthLimited()). Returns the number of splits.
    int splitAlongSegments(int p, std::span<const std::array<Vec2, 2>> segments,
                           double minArea = 0.0);
    /// The level at which splitAlongSegments stops splitting, well below the
    /// 254 that levels can hold, so that refinement can still subdivide.
    static constexpr int kMaxSplitLevel = 160;
    /// Segments, summed over elements, left crossing an element that
    /// splitAlongSegments did not split because it was at kMaxSplitLevel.
    std::int64_t bspDepthLimited() const { return bspDepthLimited_; }
    /// Leaves of patch `p` (depth-first order).
    std::vector<int> patchLeaves(int p) const;

    /// The leaf of patch `p` that contains `x` (a point on the patch), or the
    /// nearest leaf when `x` lies outside every child (rounding at edges).
    int locate(int p, Vec3 x) const;
    /// Leaves in ascending id order.
    std::vector<int> leaves() const;
    int maxLevel() const;
    /// Bytes held by the arrays (capacity).
    std::size_t bytes() const;

  private:
    void add(int patch, int parent, int level, std::uint64_t key, std::span<const Vec2> poly);

    const Scene* scene_;
    int patchCount_ = 0;
    int clusterCount_ = 0;
    std::vector<int> clusterOf_;  ///< per patch
    /// Per cluster (indexed by element id, clusters come first).
    std::vector<Vec3> boxLo_, boxHi_;
    std::vector<int> memberBegin_, memberEnd_, memberOrder_;
    std::vector<int> root_;  ///< per patch
    std::int64_t bspDepthLimited_ = 0;
    double tol_ = 0.0;       ///< length tolerance of the 2D clipping, relative to the scene
    std::vector<int> patch_, parent_, firstChild_;
    std::vector<std::uint8_t> childCount_, level_;
    std::vector<double> area_;
    std::vector<Vec3> centroid_;
    std::vector<std::uint64_t> key_;
    std::vector<std::uint32_t> polyOffset_{0};
    std::vector<Vec2> poly_;
};

}  // namespace hrad::hierarchy
