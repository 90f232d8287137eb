#include <hrad/core/sampling.h>
#include <hrad/core/vertex_weld.h>

#include <algorithm>
#include <cmath>
#include <utility>

namespace hrad {

VertexWelder::VertexWelder(double tol, Vec3 origin)
    : origin_(origin), tol_(tol), cell_(tol > 0.0 ? 4.0 * tol : 1.0) {}

std::size_t VertexWelder::KeyHash::operator()(const Key& k) const {
    return std::size_t(hashSeed(std::uint64_t(k.x) ^ (std::uint64_t(std::uint32_t(k.group)) << 40),
                                std::uint64_t(k.y), std::uint64_t(k.z)));
}

VertexWelder::Key VertexWelder::key(Vec3 p, int group) const {
    const Vec3 q = (p - origin_) / cell_;
    return {std::int64_t(std::floor(q.x)), std::int64_t(std::floor(q.y)),
            std::int64_t(std::floor(q.z)), group};
}

std::uint32_t VertexWelder::weld(Vec3 p, int group) {
    const Key k = key(p, group);
    std::uint32_t found = std::uint32_t(points_.size());
    for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
            for (int dz = -1; dz <= 1; ++dz) {
                const auto it = head_.find(Key{k.x + dx, k.y + dy, k.z + dz, group});
                if (it == head_.end()) continue;
                for (std::uint32_t id = it->second; id != kNone; id = next_[id])  // newest first
                    if (id < found && glm::length(points_[id] - p) <= tol_) found = id;
            }
    if (found < points_.size()) return found;
    points_.push_back(p);
    groups_.push_back(group);
    const auto [it, fresh] = head_.try_emplace(k, found);
    next_.push_back(fresh ? kNone : it->second);
    it->second = found;
    return found;
}

std::vector<Vec3> VertexWelder::takePoints() {
    head_.clear();
    next_.clear();
    groups_.clear();
    return std::exchange(points_, {});
}

std::vector<PointOnEdge> findPointsOnEdges(const std::vector<Vec3>& pts,
                                           const std::vector<int>& group,
                                           const std::vector<std::uint32_t>& ea,
                                           const std::vector<std::uint32_t>& eb, Vec3 origin,
                                           double tol) {
    std::vector<PointOnEdge> out;
    const std::size_t ne = ea.size();
    if (ne == 0) return out;
    double h0 = kInf;
    for (std::size_t i = 0; i < ne; ++i) {
        const double l = glm::length(pts[eb[i]] - pts[ea[i]]);
        if (l > 0.0) h0 = std::min(h0, l);
    }
    if (!std::isfinite(h0)) return out;
    h0 = std::max(h0, 4.0 * tol);
    // Scenes put their edges on round coordinates; a grid shifted off them
    // by odd fractions of a cell keeps an edge from lying on cell
    // boundaries, where it would be filed in up to six cells instead of two.
    origin -= h0 * Vec3(0.2371, 0.3719, 0.4513);
    auto cellKey = [&](int g, int level, std::int64_t x, std::int64_t y, std::int64_t z) {
        return hashSeed(std::uint64_t(level) * 0x9E3779B97F4A7C15ULL ^ std::uint64_t(x) ^
                            (std::uint64_t(g) << 32),
                        std::uint64_t(y), std::uint64_t(z));
    };
    std::vector<std::pair<std::uint64_t, std::uint32_t>> filed;
    filed.reserve(ne * 2);
    std::vector<std::uint8_t> levelUsed(64, 0);
    for (std::size_t i = 0; i < ne; ++i) {
        const Vec3 a = pts[ea[i]], b = pts[eb[i]];
        const double l = glm::length(b - a);
        const int level = l > h0 ? std::min(62, int(std::ceil(std::log2(l / h0)))) : 0;
        levelUsed[level] = 1;
        const double cs = h0 * std::ldexp(1.0, level);
        const Vec3 lo = (glm::min(a, b) - Vec3(tol) - origin) / cs;
        const Vec3 hi = (glm::max(a, b) + Vec3(tol) - origin) / cs;
        for (auto x = std::int64_t(std::floor(lo.x)); x <= std::int64_t(std::floor(hi.x)); ++x)
            for (auto y = std::int64_t(std::floor(lo.y)); y <= std::int64_t(std::floor(hi.y)); ++y)
                for (auto z = std::int64_t(std::floor(lo.z)); z <= std::int64_t(std::floor(hi.z));
                     ++z)
                    filed.emplace_back(cellKey(group[ea[i]], level, x, y, z), std::uint32_t(i));
    }
    std::sort(filed.begin(), filed.end());
    for (std::uint32_t v = 0; v < pts.size(); ++v) {
        const Vec3 p = pts[v];
        for (int level = 0; level < 63; ++level) {
            if (!levelUsed[level]) continue;
            const double cs = h0 * std::ldexp(1.0, level);
            const Vec3 q = (p - origin) / cs;
            const std::uint64_t k =
                cellKey(group[v], level, std::int64_t(std::floor(q.x)),
                        std::int64_t(std::floor(q.y)), std::int64_t(std::floor(q.z)));
            auto it = std::lower_bound(filed.begin(), filed.end(),
                                       std::pair<std::uint64_t, std::uint32_t>(k, 0));
            for (; it != filed.end() && it->first == k; ++it) {
                const std::uint32_t e = it->second;
                if (ea[e] == v || eb[e] == v) continue;
                const Vec3 a = pts[ea[e]], d = pts[eb[e]] - a;
                const double dd = glm::dot(d, d);
                if (!(dd > 0.0)) continue;
                const double t = glm::dot(p - a, d) / dd;
                const double len = std::sqrt(dd);
                if (t * len <= tol || (1.0 - t) * len <= tol) continue;
                if (glm::length(a + t * d - p) > tol) continue;
                out.push_back({e, t, v});
            }
        }
    }
    // Sorted along each edge; a hash collision of two cells can report a
    // pair twice.
    std::sort(out.begin(), out.end(), [](const PointOnEdge& x, const PointOnEdge& y) {
        return x.edge != y.edge ? x.edge < y.edge : x.t != y.t ? x.t < y.t : x.point < y.point;
    });
    out.erase(std::unique(out.begin(), out.end(),
                          [](const PointOnEdge& x, const PointOnEdge& y) {
                              return x.edge == y.edge && x.point == y.point;
                          }),
              out.end());
    return out;
}

}  // namespace hrad
