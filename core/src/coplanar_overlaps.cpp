// Cutting the overlaps of coplanar patches facing the same way
// (cutCoplanarOverlaps in scene_checks.h): each part of a surface that two
// input polygons cover is kept on one of them.
#include <hrad/core/error.h>
#include <hrad/core/log.h>
#include <hrad/core/polygon.h>
#include <hrad/core/scene_checks.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace hrad {

namespace {

using Poly2 = std::vector<Vec2>;

/// The part of convex `poly` on the left of the directed line a -> b
/// (`keepLeft`) or on its right (Sutherland-Hodgman; points on the line
/// belong to both sides).
Poly2 clipToLine(const Poly2& poly, Vec2 a, Vec2 b, bool keepLeft) {
    const Vec2 e = b - a;
    auto side = [&](Vec2 p) {
        const double s = e.x * (p.y - a.y) - e.y * (p.x - a.x);
        return keepLeft ? s : -s;
    };
    Poly2 out;
    const std::size_t k = poly.size();
    out.reserve(k + 1);
    for (std::size_t i = 0; i < k; ++i) {
        const Vec2 p = poly[i], q = poly[(i + 1) % k];
        const double dp = side(p), dq = side(q);
        if (dp >= 0.0) out.push_back(p);
        if ((dp >= 0.0) != (dq >= 0.0)) out.push_back(p + (dp / (dp - dq)) * (q - p));
    }
    return out;
}

/// `poly` without vertices within `tol` of the one before, or empty if
/// fewer than three are left or it is narrower than `tol` (its area below
/// tol times its extent: a sliver along an edge the two polygons share).
Poly2 significant(Poly2 poly, double tol) {
    Poly2 out;
    for (const Vec2& p : poly)
        if (out.empty() || glm::length(p - out.back()) > tol) out.push_back(p);
    while (out.size() > 1 && glm::length(out.front() - out.back()) <= tol) out.pop_back();
    if (out.size() < 3) return {};
    double extent = 0.0;
    for (std::size_t i = 1; i < out.size(); ++i)
        extent = std::max(extent, glm::length(out[i] - out[0]));
    if (!(std::abs(signedArea2d(out)) > tol * extent)) return {};
    return out;
}

/// Convex `p` minus convex `q` (both counter-clockwise): the disjoint
/// convex pieces p n {left of q's edges 0..i-1} n {right of edge i}.
void subtractConvex(const Poly2& p, const Poly2& q, double tol, std::vector<Poly2>& out) {
    Poly2 cur = p;
    for (std::size_t i = 0; i < q.size() && cur.size() >= 3; ++i) {
        const Vec2 a = q[i], b = q[(i + 1) % q.size()];
        Poly2 outside = significant(clipToLine(cur, a, b, false), tol);
        if (!outside.empty()) out.push_back(std::move(outside));
        cur = significant(clipToLine(cur, a, b, true), tol);
    }
}

}  // namespace

std::size_t cutCoplanarOverlaps(Scene& scene, const SceneCheckOptions& options) {
    const std::vector<std::pair<int, int>> pairs =
        findCoplanarOverlaps(scene, options.relTolerance);
    if (pairs.empty()) return 0;
    const double tol = options.relTolerance * scene.diameter();
    // Which of a pair keeps the overlap: the emitter, else the smaller, else
    // the earlier.
    auto keeps = [&](int a, int b) {
        const Patch& pa = scene.patches[std::size_t(a)];
        const Patch& pb = scene.patches[std::size_t(b)];
        const bool ea = scene.material(pa).isEmitter(), eb = scene.material(pb).isEmitter();
        if (ea != eb) return ea;
        if (pa.area != pb.area) return pa.area < pb.area;
        return a < b;
    };
    const std::size_t n = scene.patches.size();
    std::vector<std::vector<int>> over(n);  // per patch, the patches it loses overlaps to
    for (const auto& [a, b] : pairs) {
        HRAD_ASSERT(scene.patches[std::size_t(a)].twin < 0 && scene.patches[std::size_t(b)].twin < 0,
                    "coplanar overlaps are cut before two-sided surfaces are split");
        if (keeps(a, b))
            over[std::size_t(b)].push_back(a);
        else
            over[std::size_t(a)].push_back(b);
    }
    std::vector<Patch> out;
    out.reserve(n);
    std::size_t cut = 0, removed = 0, pieces = 0;
    std::vector<std::string> ex;
    for (std::size_t i = 0; i < n; ++i) {
        Patch& p = scene.patches[i];
        if (over[i].empty()) {
            out.push_back(std::move(p));
            continue;
        }
        std::vector<Poly2> cur{p.local}, next;
        for (const int a : over[i]) {
            Poly2 q;
            for (const Vec3& v : scene.patches[std::size_t(a)].vertices)
                q.push_back(p.frame.toLocal(v));
            if (signedArea2d(q) < 0.0) std::reverse(q.begin(), q.end());
            next.clear();
            for (const Poly2& c : cur) subtractConvex(c, q, tol, next);
            std::swap(cur, next);
            if (int(ex.size()) < options.maxExamples)
                ex.push_back(fmt::format("{} cut by {}", patchSource(scene, int(i)),
                                         patchSource(scene, a)));
        }
        ++cut;
        if (cur.empty()) ++removed;
        for (const Poly2& c : cur) {
            std::vector<Vec3> v;
            v.reserve(c.size());
            for (const Vec2& q : c) v.push_back(p.frame.toWorld(q));
            Scene one;  // Scene::addPatch computes the frame, area and centroid
            one.addPatch(std::move(v), p.material, p.group);
            Patch piece = std::move(one.patches.front());
            piece.sourceLine = p.sourceLine;
            piece.sourceFile = p.sourceFile;
            piece.sourceInclude = p.sourceInclude;
            out.push_back(std::move(piece));
            ++pieces;
        }
    }
    scene.patches = std::move(out);
    const std::string msg = fmt::format(
        "{} pair(s) of coplanar polygons facing the same way overlap (e.g. {}): two polygons in "
        "one place are one surface, and solved as two they reflect the light of the overlap "
        "twice (the solve can gain energy without bound); each overlap is kept once, on the "
        "polygon of the pair that emits, else the smaller, else the earlier, and cut out of the "
        "other: {} polygon(s) cut into {} convex piece(s), {} of them covered wholly and removed",
        pairs.size(), fmt::join(ex, "; "), cut, pieces, removed);
    log().warn("{}", msg);
    scene.warnings.push_back(msg);
    return pairs.size();
}

}  // namespace hrad
