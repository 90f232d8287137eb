// Coincident duplicates, coplanar overlaps and T-junctions among the patches
// of a scene.
#include <hrad/core/error.h>
#include <hrad/core/log.h>
#include <hrad/core/scene_checks.h>
#include <hrad/core/vertex_weld.h>

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <set>
#include <tuple>
#include <unordered_map>

namespace hrad {

namespace {

bool sameSource(const Patch& a, const Patch& b) {
    return a.sourceLine > 0 && a.sourceLine == b.sourceLine && a.sourceFile == b.sourceFile &&
           a.sourceInclude == b.sourceInclude;
}

// The same vertex loop within `tol`: equal vertex count, and some cyclic
// shift (the same order, so the same facing) matching every vertex.
bool sameLoop(const Patch& a, const Patch& b, double tol) {
    const std::size_t n = a.vertices.size();
    if (b.vertices.size() != n) return false;
    auto near = [tol](Vec3 p, Vec3 q) {
        return std::abs(p.x - q.x) <= tol && std::abs(p.y - q.y) <= tol &&
               std::abs(p.z - q.z) <= tol;
    };
    for (std::size_t o = 0; o < n; ++o) {
        if (!near(a.vertices[0], b.vertices[o])) continue;
        bool all = true;
        for (std::size_t k = 1; k < n && all; ++k) all = near(a.vertices[k], b.vertices[(k + o) % n]);
        if (all) return true;
    }
    return false;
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
                          SceneGeometryReport& report,
                          std::vector<std::pair<int, int>>* pairs = nullptr) {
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
                    if (sameSource(pa, pb) || sameLoop(pa, pb, tol) ||
                        !interiorsOverlap(a.poly, b.poly, tol))
                        continue;
                    ++report.coplanarOverlaps;
                    if (pairs) pairs->emplace_back(std::min(a.patch, b.patch), std::max(a.patch, b.patch));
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
    std::vector<Vec3> points;
    std::vector<int> pointPatch;
    std::vector<std::uint32_t> ea, eb;
    std::vector<std::pair<int, int>> edgeOf;  // patch and side of each edge
    for (int i = 0; i < int(scene.patches.size()); ++i) {
        const std::vector<Vec3>& v = scene.patches[i].vertices;
        const auto first = std::uint32_t(points.size());
        for (std::size_t s = 0; s < v.size(); ++s) {
            points.push_back(v[s]);
            pointPatch.push_back(i);
            ea.push_back(first + std::uint32_t(s));
            eb.push_back(first + std::uint32_t((s + 1) % v.size()));
            edgeOf.emplace_back(i, int(s));
        }
    }
    const std::vector<int> oneGroup(points.size(), 0);
    std::set<std::tuple<int, int, double, double, double>> seen;  // edge patch, edge, vertex
    for (const PointOnEdge& hit :
         findPointsOnEdges(points, oneGroup, ea, eb, scene.bounds().lo, tol)) {
        const auto [e, side] = edgeOf[hit.edge];
        const int vp = pointPatch[hit.point];
        if (vp == e || sameSource(scene.patches[vp], scene.patches[e])) continue;
        const Vec3 p = points[hit.point];
        if (!seen.emplace(e, side, p.x, p.y, p.z).second) continue;
        ++report.tJunctions;
        if (int(report.tJunctionExamples.size()) < maxExamples)
            report.tJunctionExamples.push_back({vp, e, p});
    }
}

std::vector<std::pair<int, int>> coincidentDuplicates(const Scene& scene, double tol) {
    // Centroids hashed into cells of 4 tol: a duplicate's centroid lies within
    // tol of the original's, so in the same or a neighbouring cell.
    const double cell = 4.0 * tol;
    auto key = [cell](Vec3 c) {
        return std::array<std::int64_t, 3>{std::llround(std::floor(c.x / cell)),
                                           std::llround(std::floor(c.y / cell)),
                                           std::llround(std::floor(c.z / cell))};
    };
    struct KeyHash {
        std::size_t operator()(const std::array<std::int64_t, 3>& k) const {
            return std::size_t(k[0] * 73856093) ^ std::size_t(k[1] * 19349663) ^
                   std::size_t(k[2] * 83492791);
        }
    };
    std::unordered_map<std::array<std::int64_t, 3>, std::vector<int>, KeyHash> cells;
    std::vector<std::pair<int, int>> pairs;
    for (int i = 0; i < int(scene.patches.size()); ++i) {
        const Patch& p = scene.patches[i];
        const auto k = key(p.centroid);
        int original = -1;
        for (std::int64_t dx = -1; dx <= 1 && original < 0; ++dx)
            for (std::int64_t dy = -1; dy <= 1 && original < 0; ++dy)
                for (std::int64_t dz = -1; dz <= 1 && original < 0; ++dz) {
                    auto it = cells.find({k[0] + dx, k[1] + dy, k[2] + dz});
                    if (it == cells.end()) continue;
                    for (int j : it->second)
                        if (sameLoop(scene.patches[j], p, tol)) {
                            original = j;
                            break;
                        }
                }
        if (original >= 0)
            pairs.emplace_back(original, i);
        else
            cells[k].push_back(i);  // only originals: every duplicate maps to the first
    }
    return pairs;
}

}  // namespace

std::vector<std::pair<int, int>> findCoincidentDuplicates(const Scene& scene,
                                                          double relTolerance) {
    if (scene.patches.empty()) return {};
    return coincidentDuplicates(scene, relTolerance * scene.diameter());
}

std::vector<std::pair<int, int>> findCoplanarOverlaps(const Scene& scene, double relTolerance) {
    std::vector<std::pair<int, int>> pairs;
    if (scene.patches.empty()) return pairs;
    SceneGeometryReport report;
    findCoplanarOverlaps(scene, relTolerance * scene.diameter(), 0, report, &pairs);
    std::sort(pairs.begin(), pairs.end());
    return pairs;
}

std::size_t removeCoincidentDuplicates(Scene& scene, const SceneCheckOptions& options) {
    const std::vector<std::pair<int, int>> pairs =
        findCoincidentDuplicates(scene, options.relTolerance);
    if (pairs.empty()) return 0;
    std::vector<std::string> ex;
    std::size_t otherMaterial = 0;
    bool sameFace = false;  // the first example: one face of one file read twice
    for (const auto& [a, b] : pairs) {
        HRAD_ASSERT(scene.patches[a].twin < 0 && scene.patches[b].twin < 0,
                    "duplicates are removed before two-sided surfaces are split");
        if (scene.patches[a].material != scene.patches[b].material) ++otherMaterial;
        if (int(ex.size()) < options.maxExamples) {
            const Patch& pa = scene.patches[a];
            const Patch& pb = scene.patches[b];
            if (ex.empty())
                sameFace = pa.sourceLine > 0 && pa.sourceLine == pb.sourceLine &&
                           pa.sourceFile == pb.sourceFile;
            const std::string sa = patchSource(scene, a), sb = patchSource(scene, b);
            ex.push_back(sa == sb ? fmt::format("{} twice", sa)
                                  : fmt::format("{} and {}", sa, sb));
        }
    }
    std::vector<char> drop(scene.patches.size(), 0);
    for (const auto& pr : pairs) drop[pr.second] = 1;
    std::size_t w = 0;
    for (std::size_t i = 0; i < scene.patches.size(); ++i)
        if (!drop[i]) {
            if (w != i) scene.patches[w] = std::move(scene.patches[i]);
            ++w;
        }
    scene.patches.resize(w);
    const std::string msg = fmt::format(
        "{} polygon(s) coincide with an earlier polygon facing the same way (the same "
        "vertices; e.g. {}){}: each is one surface twice, which reflects its light twice and "
        "can make the solve gain energy without bound; the later copy of each is removed{}",
        pairs.size(), fmt::join(ex, "; "),
        sameFace ? ", as when a file is included twice at the same place" : "",
        otherMaterial ? fmt::format(" ({} of them had another material than the copy kept)",
                                    otherMaterial)
                      : std::string());
    log().warn("{}", msg);
    scene.warnings.push_back(msg);
    return pairs.size();
}

std::string patchSource(const Scene& scene, int patch) {
    const Patch& p = scene.patches[patch];
    if (p.sourceFile >= 0 && p.sourceFile < int(scene.files.size()) && p.sourceLine > 0) {
        if (p.sourceInclude >= 0 && p.sourceInclude < int(scene.includeChains.size()))
            return fmt::format("{}:{}, {}", scene.files[p.sourceFile], p.sourceLine,
                               scene.includeChains[p.sourceInclude]);
        return fmt::format("{}:{}", scene.files[p.sourceFile], p.sourceLine);
    }
    return fmt::format("patch {}", patch);
}

SceneGeometryReport checkSceneGeometry(const Scene& scene, const SceneCheckOptions& options) {
    SceneGeometryReport report;
    if (scene.patches.empty()) return report;
    const double tol = options.relTolerance * scene.diameter();
    for (const auto& [a, b] : coincidentDuplicates(scene, tol)) {
        ++report.coincidentDuplicates;
        if (int(report.duplicateExamples.size()) < options.maxExamples)
            report.duplicateExamples.push_back({a, b, scene.patches[b].centroid});
    }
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
