// Display-mesh vertices on contact lines (D0) get one copy per side, so the
// shading of a gather at the vertices is sharp there and smooth inside
// regions (Lischinski, Tampieri and Greenberg 1993).
#pragma once

#include <hrad/core/math.h>
#include <hrad/core/scene.h>
#include <hrad/discontinuity/discontinuity.h>
#include <hrad/discontinuity/dm_mesh.h>

#include <array>
#include <cstdint>
#include <vector>

namespace hrad::dm {

/// One gather point of the display mesh: a vertex (or one side's copy of a
/// vertex on a D0 line) or a triangle centroid.
struct GatherPoint {
    int patch = -1;
    Vec3 x{0.0};
};

/// The display mesh with one copy of a vertex per side of every D0 line
/// through it: vertex positions and patch ids, the gather point of each
/// (moved a little into its side, and into the patch for a vertex on the
/// patch's boundary), and the triangles rewritten to the copies.
struct ContactSplitMesh {
    std::vector<Vec3> vertices;
    std::vector<int> vertexPatch;
    std::vector<GatherPoint> gather;
    std::vector<std::array<int, 3>> triangles;
    std::int64_t contactCopies = 0;
};

/// `dm` with every vertex on a D0 segment of `set` split into one copy per
/// side of the lines through it; vertices on a patch's boundary gather just
/// inside the patch. `progress` hears of the patches done.
ContactSplitMesh splitAtContacts(const Scene& scene, const DisplayMesh& dm,
                                 const DiscontinuitySet& set,
                                 const ProgressCallback& progress = {});

}  // namespace hrad::dm
