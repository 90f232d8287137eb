// Coplanar overlaps and T-junctions among the patches of a scene.
#include <hrad/core/log.h>
#include <hrad/core/scene_checks.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <set>
#include <tuple>
#include <unordered_map>

namespace hrad {

namespace {

bool sameSource(const Patch& a, const Patch& b) {
    return a.sourceLine > 0 && a.sourceLine == b.sourceLine && a.sourceFile == b.sourceFile;
}

// Separating axis test for two convex polygons in 2D: their interiors
// overlap by more than `tol` along every edge normal of either polygon.
bool interiorsOverlap(const std::vector<Vec2>& p, const std::vector<Vec2>& q, double tol) {
    auto separated = [&](const std::vector<Vec2>& poly) {
        const std::size_t n = poly.size();
        for (std::size_t i = 0; i < n; ++i) {
            const Vec2 e = poly[(i + 1) % n] - poly[i];
            const double len = glm::length(e);
            if (len <= 0.0) continue;
            const Vec2 axis(-e.y / len, e.x / len);
            double pLo = kInf, pHi = -kInf, qLo = kInf, qHi = -kInf;
            for (Vec2 v : p) {
                pLo = std::min(pLo, glm::dot(v, axis));
                pHi = std::max(pHi, glm::dot(v, axis));
            }
            for (Vec2 v : q) {
                qLo = std::min(qLo, glm::dot(v, axis));
                qHi = std::max(qHi, glm::dot(v, axis));
            }
            if (std::min(pHi, qHi) - std::max(pLo, qLo) <= tol) return true;
        }
        return false;
    };
    return !separated(p) && !separated(q);
}

void findCoplanarOverlaps(const Scene& scene, double tol, int maxExamples,
                          SceneGeometryReport& report) {
    const int n = int(scene.patches.size());
    // Planes: bucket by the normal rounded to 1e-6, then sort by offset.
    struct PlaneKey {
        std::int64_t nx, ny, nz;
        double offset;
        int patch;
    };
    std::vector<PlaneKey> keys;
    keys.reserve(n);
    for (int i = 0; i < n; ++i) {
        const Patch& p = scene.patches[i];
        const Vec3 nrm = p.frame.n;
        keys.push_back({std::llround(nrm.x * 1e6), std::llround(nrm.y * 1e6),
                        std::llround(nrm.z * 1e6), glm::dot(nrm, p.centroid), i});
    }
    std::sort(keys.begin(), keys.end(), [](const PlaneKey& a, const PlaneKey& b) {
        return std::tie(a.nx, a.ny, a.nz, a.offset) < std::tie(b.nx, b.ny, b.nz, b.offset);
    });
    std::size_t begin = 0;
    while (begin < keys.size()) {
        // One plane: same normal bucket, offsets chained within tol.
        std::size_t end = begin + 1;
        while (end < keys.size() && keys[end].nx == keys[begin].nx &&
               keys[end].ny == keys[begin].ny && keys[end].nz == keys[begin].nz &&
               keys[end].offset - keys[end - 1].offset <= tol)
            ++end;
        if (end - begin >= 2) {
            // Sweep along u of the first patch's frame over 2D boxes.
            const Frame& frame = scene.patches[keys[begin].patch].frame;
            struct Item {
                int patch;
                std::vector<Vec2> poly;
                Vec2 lo, hi;
            };
            std::vector<Item> items;
            for (std::size_t k = begin; k < end; ++k) {
                Item it{keys[k].patch, {}, Vec2(kInf), Vec2(-kInf)};
                for (const Vec3& v : scene.patches[it.patch].vertices) {
                    const Vec2 q = frame.toLocal(v);
                    it.poly.push_back(q);
                    it.lo = glm::min(it.lo, q);
                    it.hi = glm::max(it.hi, q);
                }
                items.push_back(std::move(it));
            }
            std::sort(items.begin(), items.end(),
                      [](const Item& a, const Item& b) { return a.lo.x < b.lo.x; });
            std::vector<int> active;
            for (int i = 0; i < int(items.size()); ++i) {
                const Item& a = items[i];
                active.erase(std::remove_if(active.begin(), active.end(),
                                            [&](int j) { return items[j].hi.x <= a.lo.x + tol; }),
                             active.end());
                for (int j : active) {
                    const Item& b = items[j];
                    if (std::min(a.hi.y, b.hi.y) - std::max(a.lo.y, b.lo.y) <= tol) continue;
                    const Patch& pa = scene.patches[a.patch];
                    const Patch& pb = scene.patches[b.patch];
                    if (sameSource(pa, pb) || !interiorsOverlap(a.poly, b.poly, tol)) continue;
                    ++report.coplanarOverlaps;
                    if (int(report.overlapExamples.size()) < maxExamples)
                        report.overlapExamples.push_back({std::min(a.patch, b.patch),
                                                          std::max(a.patch, b.patch),
                                                          0.5 * (pa.centroid + pb.centroid)});
                }
                active.push_back(i);
            }
        }
        begin = end;
    }
}

void findTJunctions(const Scene& scene, double tol, int maxExamples, SceneGeometryReport& report) {
    struct VertexRef {
        Vec3 p;
        int patch;
    };
    std::vector<VertexRef> verts;
    for (int i = 0; i < int(scene.patches.size()); ++i)
        for (const Vec3& v : scene.patches[i].vertices) verts.push_back({v, i});
    if (verts.empty()) return;

    // A uniform grid of about one vertex per cell for vertices spread through
    // the volume, and no coarser than the mean edge where they lie on a few
    // surfaces (a flat grid of 200,000 quads would otherwise put thousands
    // of vertices in the cells around each edge).
    const Bounds3 box = scene.bounds();
    const double extent = std::max(box.diagonal(), 1e-300);
    double edgeSum = 0.0;
    for (const Patch& p : scene.patches)
        for (std::size_t s = 0; s < p.vertices.size(); ++s)
            edgeSum += glm::length(p.vertices[(s + 1) % p.vertices.size()] - p.vertices[s]);
    const double meanEdge = edgeSum / double(verts.size());
    const double cell = std::max(std::min(extent / std::cbrt(double(verts.size())), meanEdge),
                                 4.0 * tol + 1e-12 * extent);
    auto coord = [&](double x, double lo) { return std::int64_t(std::floor((x - lo) / cell)); };
    auto key = [](std::int64_t i, std::int64_t j, std::int64_t k) {
        return (std::uint64_t(i) * 73856093u) ^ (std::uint64_t(j) * 19349663u) ^
               (std::uint64_t(k) * 83492791u);
    };
    struct Cell {
        std::int64_t i, j, k;
        std::vector<int> verts;
    };
    std::unordered_map<std::uint64_t, std::vector<Cell>> grid;
    auto cellOf = [&](std::int64_t i, std::int64_t j, std::int64_t k) -> const Cell* {
        auto it = grid.find(key(i, j, k));
        if (it == grid.end()) return nullptr;
        for (const Cell& c : it->second)
            if (c.i == i && c.j == j && c.k == k) return &c;
        return nullptr;
    };
    for (int v = 0; v < int(verts.size()); ++v) {
        const Vec3& p = verts[v].p;
        const std::int64_t i = coord(p.x, box.lo.x), j = coord(p.y, box.lo.y),
                           k = coord(p.z, box.lo.z);
        auto& bucket = grid[key(i, j, k)];
        auto it = std::find_if(bucket.begin(), bucket.end(),
                               [&](const Cell& c) { return c.i == i && c.j == j && c.k == k; });
        if (it == bucket.end()) it = bucket.insert(bucket.end(), Cell{i, j, k, {}});
        it->verts.push_back(v);
    }

    std::set<std::tuple<int, int, double, double, double>> seen;  // edge patch, edge, vertex
    std::vector<std::tuple<std::int64_t, std::int64_t, std::int64_t>> cells;
    for (int e = 0; e < int(scene.patches.size()); ++e) {
        const Patch& pe = scene.patches[e];
        const std::size_t m = pe.vertices.size();
        for (std::size_t s = 0; s < m; ++s) {
            const Vec3 a = pe.vertices[s], b = pe.vertices[(s + 1) % m];
            const Vec3 d = b - a;
            const double len = glm::length(d);
            if (len <= 2.0 * tol) continue;
            cells.clear();
            // The cells of the edge's box grown by the tolerance when there are
            // few (an edge of about a cell, as in a mesh: a handful of cells);
            // else, for long slanted edges, the cells within one cell of
            // points spaced half a cell along the edge.
            const Vec3 blo = glm::min(a, b) - Vec3(tol), bhi = glm::max(a, b) + Vec3(tol);
            const std::int64_t i0 = coord(blo.x, box.lo.x), i1 = coord(bhi.x, box.lo.x);
            const std::int64_t j0 = coord(blo.y, box.lo.y), j1 = coord(bhi.y, box.lo.y);
            const std::int64_t k0 = coord(blo.z, box.lo.z), k1 = coord(bhi.z, box.lo.z);
            const double boxCells = double(i1 - i0 + 1) * double(j1 - j0 + 1) * double(k1 - k0 + 1);
            const int steps = 1 + int(std::ceil(2.0 * len / cell));
            if (boxCells <= 27.0 * double(steps + 1)) {
                for (std::int64_t ci = i0; ci <= i1; ++ci)
                    for (std::int64_t cj = j0; cj <= j1; ++cj)
                        for (std::int64_t ck = k0; ck <= k1; ++ck) cells.emplace_back(ci, cj, ck);
            } else {
                for (int t = 0; t <= steps; ++t) {
                    const Vec3 x = a + (double(t) / steps) * d;
                    const std::int64_t ci = coord(x.x, box.lo.x), cj = coord(x.y, box.lo.y),
                                       ck = coord(x.z, box.lo.z);
                    for (int di = -1; di <= 1; ++di)
                        for (int dj = -1; dj <= 1; ++dj)
                            for (int dk = -1; dk <= 1; ++dk)
                                cells.emplace_back(ci + di, cj + dj, ck + dk);
                }
                std::sort(cells.begin(), cells.end());
                cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
            }
            for (const auto& [ci, cj, ck] : cells) {
                const Cell* c = cellOf(ci, cj, ck);
                if (!c) continue;
                for (int v : c->verts) {
                    const VertexRef& vr = verts[v];
                    if (vr.patch == e || sameSource(scene.patches[vr.patch], pe)) continue;
                    const double t = glm::dot(vr.p - a, d) / (len * len);
                    if (t * len <= tol || (1.0 - t) * len <= tol) continue;  // at or beyond an end
                    if (glm::length(vr.p - (a + t * d)) > tol) continue;
                    if (!seen.emplace(e, int(s), vr.p.x, vr.p.y, vr.p.z).second) continue;
                    ++report.tJunctions;
                    if (int(report.tJunctionExamples.size()) < maxExamples)
                        report.tJunctionExamples.push_back({vr.patch, e, vr.p});
                }
            }
        }
    }
}

}  // namespace

std::string patchSource(const Scene& scene, int patch) {
    const Patch& p = scene.patches[patch];
    if (p.sourceFile >= 0 && p.sourceFile < int(scene.files.size()) && p.sourceLine > 0)
        return fmt::format("{}:{}", scene.files[p.sourceFile], p.sourceLine);
    return fmt::format("patch {}", patch);
}

SceneGeometryReport checkSceneGeometry(const Scene& scene, const SceneCheckOptions& options) {
    SceneGeometryReport report;
    if (scene.patches.empty()) return report;
    const double tol = options.relTolerance * scene.diameter();
    findCoplanarOverlaps(scene, tol, options.maxExamples, report);
    findTJunctions(scene, tol, options.maxExamples, report);
    return report;
}

SceneGeometryReport warnGeometryDefects(Scene& scene, const SceneCheckOptions& options) {
    const SceneGeometryReport r = checkSceneGeometry(scene, options);
    auto emit = [&](const std::string& msg) {
        log().warn("{}", msg);
        scene.warnings.push_back(msg);
    };
    if (r.coplanarOverlaps > 0) {
        std::vector<std::string> ex;
        for (const GeometryDefect& d : r.overlapExamples)
            ex.push_back(fmt::format("{} and {}", patchSource(scene, d.patchA),
                                     patchSource(scene, d.patchB)));
        emit(fmt::format(
            "{} pair(s) of coplanar polygons facing the same way overlap (e.g. {}): every method "
            "solves each as its own surface, so the overlap reflects light twice and renders "
            "with z-fighting; remove one of each pair",
            r.coplanarOverlaps, fmt::join(ex, "; ")));
    }
    if (r.tJunctions > 0) {
        std::vector<std::string> ex;
        for (const GeometryDefect& d : r.tJunctionExamples)
            ex.push_back(fmt::format("{} at ({:.6g}, {:.6g}, {:.6g}) on an edge of {}",
                                     patchSource(scene, d.patchA), d.where.x, d.where.y, d.where.z,
                                     patchSource(scene, d.patchB)));
        // The log gets one short line (the built-in Cornell box has 8, known
        // and harmless); stats.json and `hrad info` keep the examples.
        log().warn(
            "{} T-junction(s){}: uniform, progressive and adaptive vertex values may "
            "crack there (`hrad info` lists examples)",
            r.tJunctions, ex.empty() ? std::string() : ", e.g. " + ex.front());
        scene.warnings.push_back(fmt::format(
            "{} T-junction(s), vertices inside another polygon's edge (e.g. {}): the hierarchical "
            "mesh splits such edges, uniform, progressive and adaptive vertex values may crack "
            "there",
            r.tJunctions, fmt::join(ex, "; ")));
    }
    return r;
}

}  // namespace hrad
