#include "topology.h"

#include <hrad/core/vertex_weld.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>

namespace hrad::dm {

SceneTopology buildTopology(const Scene& scene, double tol, ProgressReporter& report) {
    SceneTopology t;
    VertexWelder welder(tol, scene.bounds().lo);
    auto weld = [&](Vec3 p) {
        const int id = int(welder.weld(p));
        if (id == int(t.vertexFaces.size())) t.vertexFaces.emplace_back();
        return id;
    };
    std::unordered_map<std::uint64_t, int> edgeIds;
    t.patchVertex.resize(scene.patches.size());
    t.patchEdge.resize(scene.patches.size());
    for (std::size_t p = 0; p < scene.patches.size(); ++p) {
        report.advance(1);
        const auto& verts = scene.patches[p].vertices;
        for (const Vec3& v : verts) {
            const int id = weld(v);
            t.patchVertex[p].push_back(id);
            auto& vf = t.vertexFaces[id];
            if (vf.empty() || vf.back() != int(p)) vf.push_back(int(p));
        }
        const std::size_t k = verts.size();
        for (std::size_t i = 0; i < k; ++i) {
            int a = t.patchVertex[p][i], b = t.patchVertex[p][(i + 1) % k];
            if (a > b) std::swap(a, b);
            const std::uint64_t key = (std::uint64_t(std::uint32_t(a)) << 32) | std::uint32_t(b);
            auto [it, inserted] = edgeIds.try_emplace(key, int(t.edges.size()));
            if (inserted) t.edges.push_back({a, b, {}});
            t.edges[it->second].faces.push_back(int(p));
            t.patchEdge[p].push_back(it->second);
        }
    }
    t.position = welder.takePoints();
    return t;
}

bool clipToConvex2d(const std::vector<Vec2>& poly, Vec2& a, Vec2& b, double tol) {
    double t0 = 0, t1 = 1;
    const std::size_t k = poly.size();
    for (std::size_t i = 0; i < k; ++i) {
        const Vec2 p = poly[i], q = poly[(i + 1) % k];
        const Vec2 e = q - p;
        const double len = glm::length(e);
        if (len <= 0) continue;
        // Within tol of the boundary counts as on it; cuts are at the boundary itself.
        double fa = cross2(e, a - p) / len, fb = cross2(e, b - p) / len;
        if (fa < 0 && fa >= -tol) fa = 0;
        if (fb < 0 && fb >= -tol) fb = 0;
        if (!clipParam(fa, fb, t0, t1)) return false;
    }
    const Vec2 d = b - a;
    const Vec2 na = a + t0 * d, nb = a + t1 * d;
    a = na;
    b = nb;
    return true;
}

bool onPolygonBoundary2d(const std::vector<Vec2>& poly, Vec2 a, Vec2 b, double tol) {
    const std::size_t k = poly.size();
    for (std::size_t i = 0; i < k; ++i) {
        const Vec2 p = poly[i], q = poly[(i + 1) % k];
        const Vec2 e = q - p;
        const double len = glm::length(e);
        if (len <= 0) continue;
        if (std::abs(cross2(e, a - p)) / len <= tol && std::abs(cross2(e, b - p)) / len <= tol)
            return true;
    }
    return false;
}

}  // namespace hrad::dm
