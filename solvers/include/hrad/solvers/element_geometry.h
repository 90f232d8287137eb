// Element polygons in flat arrays with their planes: what the per-pair loops of
// the form-factor matrix, progressive shooting and substructuring read.
#pragma once

#include <hrad/core/math.h>
#include <hrad/core/scene.h>
#include <hrad/core/uniform_mesh.h>

#include <cstdint>
#include <span>
#include <vector>

namespace hrad::solvers {

/// Convex planar elements, each with its owning scene patch and that patch's
/// normal. Polygons are stored back to back: element e is
/// points[offset[e], offset[e+1]).
struct ElementSet {
    std::vector<Vec3> points;
    std::vector<std::uint32_t> offset{0};
    std::vector<Vec3> normal;
    std::vector<int> patch;
    std::vector<double> area;
    std::vector<Vec3> centroid;
    /// Distance below which a vertex counts as lying in another element's
    /// plane: 1e-7 of the scene diameter.
    double planeTolerance = 0.0;

    std::size_t size() const { return patch.size(); }
    std::span<const Vec3> polygon(std::size_t e) const {
        return {points.data() + offset[e], points.data() + offset[e + 1]};
    }
    /// Append a polygon (area and centroid are computed here).
    void add(std::span<const Vec3> poly, Vec3 n, int patchId);
};

/// The elements of a uniform mesh, normals taken from their patches.
ElementSet elementSet(const Scene& scene, const UniformMesh& mesh);

/// True if some vertex of `poly` lies in front of the plane through `p` with
/// normal `n` by more than `tol`.
bool partlyInFront(std::span<const Vec3> poly, Vec3 p, Vec3 n, double tol);

/// The pair culling of the uniform method: two elements can exchange energy
/// only if neither lies wholly behind (or in) the other's plane. Elements of
/// the same patch never interact (they are coplanar).
inline bool mayInteract(std::span<const Vec3> a, Vec3 na, std::span<const Vec3> b, Vec3 nb,
                        double tol) {
    return partlyInFront(b, a[0], na, tol) && partlyInFront(a, b[0], nb, tol);
}
inline bool mayInteract(const ElementSet& s, std::size_t i, std::size_t j) {
    return s.patch[i] != s.patch[j] &&
           mayInteract(s.polygon(i), s.normal[i], s.polygon(j), s.normal[j], s.planeTolerance);
}

}  // namespace hrad::solvers
