#include <hrad/discontinuity/contact_split.h>

#include <hrad/core/segment_distance.h>

#include <algorithm>
#include <cmath>
#include <map>

namespace hrad::dm {

ContactSplitMesh splitAtContacts(const Scene& scene, const DisplayMesh& dm,
                                 const DiscontinuitySet& set, const ProgressCallback& progress) {
    ContactSplitMesh out;
    out.vertices = dm.vertices;
    out.vertexPatch = dm.vertexPatch;
    out.triangles = dm.triangles;
    out.gather.resize(dm.vertices.size());
    for (std::size_t v = 0; v < dm.vertices.size(); ++v)
        out.gather[v] = {dm.vertexPatch[v], dm.vertices[v]};
    const double diameter = std::max(scene.diameter(), 1e-300);
    const double tol = 1e-7 * diameter;
    const double nudge = 1e-4 * diameter;
    const int np = int(scene.patches.size());
    ProgressReporter report(progress, "display mesh (contact split)", std::uint64_t(np), "patches");
    for (int p = 0; p < np; ++p) {
        report.advance(1);
        std::vector<const DiscontinuitySegment*> d0;
        if (p < int(set.perPatch.size()))
            for (const auto& s : set.perPatch[p])
                if (s.order == 0) d0.push_back(&s);
        // The D0 segments in the cells of a grid over the patch that their
        // boxes (grown by tol) overlap, so a vertex tests only those nearby.
        Vec2 lo(kInf), hi(-kInf);
        for (const Vec2& c : scene.patches[p].local) {
            lo = glm::min(lo, c);
            hi = glm::max(hi, c);
        }
        const double cell = std::max(
            {std::max(hi.x - lo.x, hi.y - lo.y) / std::max(1.0, std::sqrt(double(d0.size()))),
             4.0 * tol, 1e-300});
        const auto cellOf = [&](double x, double y) {
            return std::pair{std::int64_t(std::floor((x - lo.x) / cell)),
                             std::int64_t(std::floor((y - lo.y) / cell))};
        };
        std::map<std::pair<std::int64_t, std::int64_t>, std::vector<int>> grid;
        for (int k = 0; k < int(d0.size()); ++k) {
            const Vec2 a = glm::min(d0[k]->a, d0[k]->b) - Vec2(tol),
                       b = glm::max(d0[k]->a, d0[k]->b) + Vec2(tol);
            const auto [i0, j0] = cellOf(a.x, a.y);
            const auto [i1, j1] = cellOf(b.x, b.y);
            for (std::int64_t i = i0; i <= i1; ++i)
                for (std::int64_t j = j0; j <= j1; ++j) grid[{i, j}].push_back(k);
        }
        const int v0 = dm.patchVertexBegin[p], v1 = dm.patchVertexBegin[p + 1];
        const int t0 = dm.patchTriangleBegin[p], t1 = dm.patchTriangleBegin[p + 1];
        // Triangles around each vertex of the patch.
        std::vector<std::vector<int>> around(std::size_t(v1 - v0));
        for (int t = t0; t < t1; ++t)
            for (int c = 0; c < 3; ++c) around[dm.triangles[t][c] - v0].push_back(t);
        for (int v = v0; v < v1; ++v) {
            const Vec2 q = dm.local[v];
            std::vector<const DiscontinuitySegment*> through;
            if (const auto it = grid.find(cellOf(q.x, q.y)); it != grid.end())
                for (const int k : it->second)
                    if (segmentDistance(q, d0[k]->a, d0[k]->b) <= tol) through.push_back(d0[k]);
            // A point on the patch's boundary sees a neighbour across a crease
            // edge-on, where the irradiance has its limit from the inside only:
            // gather just inside the patch.
            const auto& poly = scene.patches[p].local;
            bool onBoundary = false;
            for (std::size_t i = 0; i < poly.size() && !onBoundary; ++i)
                onBoundary = segmentDistance(q, poly[i], poly[(i + 1) % poly.size()]) <= tol;
            if ((through.empty() && !onBoundary) || around[v - v0].empty()) continue;
            // Group the incident triangles by the side of every line through v.
            std::map<std::vector<int>, std::vector<int>> groups;
            for (const int t : around[v - v0]) {
                const auto& tri = dm.triangles[t];
                const Vec2 c = (dm.local[tri[0]] + dm.local[tri[1]] + dm.local[tri[2]]) / 3.0;
                std::vector<int> sig;
                for (const auto* s : through) sig.push_back(cross2(s->b - s->a, c - s->a) > 0.0);
                groups[sig].push_back(t);
            }
            bool first = true;
            for (const auto& [sig, tris] : groups) {
                int id = v;
                if (!first) {
                    id = int(out.vertices.size());
                    out.vertices.push_back(dm.vertices[v]);
                    out.vertexPatch.push_back(p);
                    out.gather.push_back({});
                    ++out.contactCopies;
                }
                first = false;
                Vec3 mean(0.0);
                for (const int t : tris) {
                    const auto& tri = dm.triangles[t];
                    mean += (dm.vertices[tri[0]] + dm.vertices[tri[1]] + dm.vertices[tri[2]]) / 3.0;
                    for (int& c : out.triangles[t])
                        if (c == v) c = id;
                }
                mean /= double(tris.size());
                const Vec3 d = mean - dm.vertices[v];
                const double len = glm::length(d);
                const Vec3 x = len > 0.0 ? dm.vertices[v] + d * (std::min(nudge, 0.25 * len) / len)
                                         : dm.vertices[v];
                out.gather[id] = {p, x};
            }
        }
    }
    return out;
}

}  // namespace hrad::dm
