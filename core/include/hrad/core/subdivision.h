// The regular four-way split of a quad or a triangle, shared by every
// element tree (the hierarchy's and adaptive substructuring's), so that the
// two subdivide alike:
//   - a quad into four bilinear quarters at its edge midpoints and the mean
//     of its corners (a quadtree over the quad's parameter square; for a
//     planar quad the iso-lines are straight, so the quarters tile it);
//   - a triangle into four at its edge midpoints, the middle one last,
//     starting at the midpoint of edge 0-1.
// Children keep the parent's orientation.
#pragma once

#include <array>
#include <cstddef>
#include <span>

namespace hrad {

/// Four children of corner count `corners` (3 or 4), in a fixed order that
/// names them (child k of an element is seeded by k + 1).
template <class V>
struct RegularSplit {
    std::array<std::array<V, 4>, 4> child{};
    int corners = 0;
    std::span<const V> operator[](std::size_t k) const {
        return {child[k].data(), std::size_t(corners)};
    }
};

/// The regular split of quad or triangle `p` (2D or 3D points).
template <class V>
RegularSplit<V> regularSplit(std::span<const V> p) {
    RegularSplit<V> s;
    s.corners = int(p.size());
    if (p.size() == 4) {
        const V m01 = 0.5 * (p[0] + p[1]), m12 = 0.5 * (p[1] + p[2]);
        const V m23 = 0.5 * (p[2] + p[3]), m30 = 0.5 * (p[3] + p[0]);
        const V c = 0.25 * (p[0] + p[1] + p[2] + p[3]);
        s.child = {
            {{p[0], m01, c, m30}, {m01, p[1], m12, c}, {c, m12, p[2], m23}, {m30, c, m23, p[3]}}};
    } else {
        const V m01 = 0.5 * (p[0] + p[1]), m12 = 0.5 * (p[1] + p[2]), m20 = 0.5 * (p[2] + p[0]);
        s.child = {{{p[0], m01, m20, V{}},
                    {m01, p[1], m12, V{}},
                    {m20, m12, p[2], V{}},
                    {m01, m12, m20, V{}}}};
    }
    return s;
}

}  // namespace hrad
