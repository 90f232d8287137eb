#include <hrad/core/polygon.h>
#include <hrad/solvers/element_geometry.h>

namespace hrad::solvers {

void ElementSet::add(std::span<const Vec3> poly, Vec3 n, int patchId) {
    points.insert(points.end(), poly.begin(), poly.end());
    offset.push_back(std::uint32_t(points.size()));
    normal.push_back(n);
    patch.push_back(patchId);
    area.push_back(polygonArea(poly));
    centroid.push_back(polygonCentroid(poly));
}

ElementSet elementSet(const Scene& scene, const UniformMesh& mesh) {
    ElementSet s;
    s.planeTolerance = 1e-7 * scene.diameter();
    const std::size_t n = mesh.size();
    s.points.reserve(mesh.corners.size());
    s.offset.reserve(n + 1);
    s.normal.reserve(n);
    s.patch.reserve(n);
    s.area.reserve(n);
    s.centroid.reserve(n);
    for (std::size_t e = 0; e < n; ++e) {
        for (std::uint32_t k = mesh.cornerOffset[e]; k < mesh.cornerOffset[e + 1]; ++k)
            s.points.push_back(mesh.vertices[mesh.corners[k]]);
        s.offset.push_back(std::uint32_t(s.points.size()));
        s.normal.push_back(scene.patches[mesh.patch[e]].normal());
        s.patch.push_back(mesh.patch[e]);
        s.area.push_back(mesh.area[e]);
        s.centroid.push_back(mesh.centroid[e]);
    }
    return s;
}

bool partlyInFront(std::span<const Vec3> poly, Vec3 p, Vec3 n, double tol) {
    for (const Vec3& v : poly)
        if (glm::dot(v - p, n) > tol) return true;
    return false;
}

}  // namespace hrad::solvers
