#include "topology.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <unordered_map>

namespace hrad::dm {

namespace {

struct CellHash {
    std::size_t operator()(const std::array<std::int64_t, 3>& c) const {
        return std::size_t(c[0] * 73856093LL ^ c[1] * 19349663LL ^ c[2] * 83492791LL);
    }
};

}  // namespace

SceneTopology buildTopology(const Scene& scene, double tol, ProgressReporter& report) {
    SceneTopology t;
    const double cell = std::max(tol, 1e-300) * 4.0;
    std::unordered_map<std::array<std::int64_t, 3>, std::vector<int>, CellHash> grid;
    auto cellOf = [&](Vec3 p) {
        return std::array<std::int64_t, 3>{std::int64_t(std::floor(p.x / cell)),
                                           std::int64_t(std::floor(p.y / cell)),
                                           std::int64_t(std::floor(p.z / cell))};
    };
    auto weld = [&](Vec3 p) {
        const auto c = cellOf(p);
        for (int dx = -1; dx <= 1; ++dx)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dz = -1; dz <= 1; ++dz) {
                    auto it = grid.find({c[0] + dx, c[1] + dy, c[2] + dz});
                    if (it == grid.end()) continue;
                    for (int id : it->second)
                        if (glm::length(t.position[id] - p) <= tol) return id;
                }
        const int id = int(t.position.size());
        t.position.push_back(p);
        t.vertexFaces.emplace_back();
        grid[c].push_back(id);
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
