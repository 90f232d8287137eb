// A cluster hierarchy over the patches of a scene (Smits, Arvo and Greenberg
// 1994; Sillion 1995): a binary bounding-volume hierarchy built top-down with
// binned surface-area-heuristic splits (Wald 2007), O(n log n) in the patch
// count. Every leaf holds one patch; every inner node is a cluster, a volume
// that stands for the patches below it in the element tree.
#pragma once

#include <hrad/core/math.h>
#include <hrad/core/scene.h>

#include <vector>

namespace hrad::hierarchy {

struct ClusterBvh {
    struct Node {
        Vec3 lo{kInf}, hi{-kInf};  ///< bounding box of the patches below
        int child[2] = {-1, -1};   ///< inner node: its two children
        int patch = -1;            ///< leaf: its patch
        int begin = 0, end = 0;    ///< the patches below: order[begin, end)
    };
    /// Node 0 is the root (a leaf when the scene has one patch).
    std::vector<Node> nodes;
    /// The patches in the order of the leaves, so that every node's patches
    /// are contiguous.
    std::vector<int> order;
};

/// Binned SAH (16 bins on each axis, over the patches' box centres); a node
/// whose centres coincide is split in the middle of its patch list.
ClusterBvh buildClusterBvh(const Scene& scene);

}  // namespace hrad::hierarchy
