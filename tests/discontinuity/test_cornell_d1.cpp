// The Cornell box's discontinuities have orders 0 and 2 only. D1 (Heckbert
// 1992) needs an occluder edge coplanar with an edge of the light: the
// wedge plane through a light vertex and an occluder edge then holds a light
// edge too. The Cornell light is axis-aligned at the ceiling's height, and
// the blocks are turned by about 17 degrees with no vertex in the vertical
// planes of the light's edges, so no edge in front of the light lies in a
// plane with one of its edges (those of the ceiling do, but they lie in the
// light's plane; the room's corner edges are parallel to the light's, but
// concave, so no silhouettes). Moved so that a vertical edge of the short
// block lies in such a plane, the box gets its D1 segments.
#include <hrad/core/builtin_scenes.h>
#include <hrad/discontinuity/discontinuity.h>

#include <gtest/gtest.h>

#include <cmath>

using namespace hrad;
using namespace hrad::dm;

namespace {

/// Pairs of a light edge and a coplanar edge (lines in one plane: parallel
/// or meeting) that lies partly in front of the light and off the room's
/// walls: the blocks' edges. The walls' edges along the room's corners are
/// parallel to the light's, but concave: the light sees both their faces,
/// so they are no silhouettes and cast nothing.
int coplanarEdgePairs(const Scene& s) {
    const double tol = 1e-9 * s.diameter();
    const Bounds3 room = s.bounds();
    auto onWalls = [&](Vec3 v) {
        for (int c = 0; c < 3; ++c)
            if (std::abs(v[c] - room.lo[c]) <= tol || std::abs(v[c] - room.hi[c]) <= tol)
                return true;
        return false;
    };
    int pairs = 0;
    for (const Patch& L : s.patches) {
        if (!s.material(L).isEmitter()) continue;
        const Vec3 n = L.normal();
        for (std::size_t i = 0; i < L.vertices.size(); ++i) {
            const Vec3 p = L.vertices[i], q = L.vertices[(i + 1) % L.vertices.size()];
            for (const Patch& O : s.patches) {
                if (&O == &L) continue;
                for (std::size_t k = 0; k < O.vertices.size(); ++k) {
                    const Vec3 a = O.vertices[k], b = O.vertices[(k + 1) % O.vertices.size()];
                    if (std::max(glm::dot(a - p, n), glm::dot(b - p, n)) <= tol) continue;
                    if (onWalls(a) && onWalls(b)) continue;
                    const Vec3 m = glm::cross(q - p, b - a);
                    const double len = glm::length(m);
                    const bool coplanar = len <= 1e-12 * glm::length(q - p) * glm::length(b - a) ||
                                          std::abs(glm::dot(m / len, a - p)) <= tol;
                    pairs += coplanar;
                }
            }
        }
    }
    return pairs;
}

}  // namespace

TEST(CornellDiscontinuities, D1OnlyWhereAnEdgeIsCoplanarWithTheLightsEdges) {
    const Scene cornell = builtinScene("cornell");
    EXPECT_EQ(coplanarEdgePairs(cornell), 0);
    const DiscontinuitySet set = computeDiscontinuities(cornell);
    EXPECT_EQ(set.stats.segmentsByOrder[1], 0);
    EXPECT_GT(set.stats.segmentsByOrder[2], 0);

    // The short block (every vertex at most 165 high, below the tall
    // block's 330) moved by 60 towards the back: its corner (240, 272) comes
    // to z = 332, the plane of the light's back edge, and the block lies in
    // front of that plane, so the plane supports it along that vertical edge.
    Scene moved;
    moved.materials = cornell.materials;
    int shifted = 0;
    for (const Patch& p : cornell.patches) {
        bool block = !cornell.material(p).isEmitter();
        for (const Vec3& v : p.vertices)
            block = block && v.y <= 165.0 + 1e-9 && v.y >= -1e-9 && v.x >= 82.0 - 1e-9 &&
                    v.x <= 290.0 + 1e-9 && v.z >= 65.0 - 1e-9 && v.z <= 272.0 + 1e-9;
        std::vector<Vec3> verts = p.vertices;
        if (block) {
            for (Vec3& v : verts) v.z += 60.0;
            ++shifted;
        }
        moved.addPatch(verts, p.material);
    }
    ASSERT_EQ(shifted, 5);  // the four sides and the top
    EXPECT_GT(coplanarEdgePairs(moved), 0);
    const DiscontinuitySet m = computeDiscontinuities(moved);
    EXPECT_GT(m.stats.segmentsByOrder[1], 0);
}
