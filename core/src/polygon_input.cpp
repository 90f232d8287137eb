#include "polygon_input.h"

#include <hrad/core/error.h>
#include <hrad/core/log.h>

namespace hrad {

void warnInput(Scene& scene, const std::string& msg) {
    log().warn("{}", msg);
    scene.warnings.push_back(msg);
}

void addInputPolygon(Scene& scene, const std::vector<Vec3>& poly, int material, int group,
                     const std::string& file, int line, int fileIndex,
                     const PolygonInputOptions& opts, PolygonSplitLog& split,
                     const std::string& where) {
    const double diam = polygonDiameter(poly);
    const double area = polygonArea(poly);
    if (!std::isfinite(area) || !std::isfinite(diam))
        throw InputError(file, line, "polygon too large: its area overflows" + where);
    if (!(area > opts.minRelativeArea * diam * diam))
        throw InputError(file, line,
                         fmt::format("polygon has zero or near-zero area ({:g}, diameter "
                                     "{:g}): degenerate or collinear vertices{}",
                                     area, diam, where));
    const bool planar = planarityDeviation(poly) <= opts.planarityTolerance * diam;
    // Work in the plane of the Newell normal.
    const Vec3 n = glm::normalize(newellNormal(poly));
    const Frame f = Frame::fromNormal(poly[0], n, poly[1] - poly[0]);
    std::vector<Vec2> loc;
    for (const Vec3& p : poly) loc.push_back(f.toLocal(p));
    if (opts.refuseSelfIntersection)
        if (const auto x = selfIntersection2d(loc)) {
            const int k = int(poly.size());
            if (x->first == x->second)
                throw InputError(file, line,
                                 "polygon winds around more than once (self-intersecting): "
                                 "split it into simple polygons" +
                                     where);
            throw InputError(file, line,
                             fmt::format("polygon intersects itself (edges {}-{} and {}-{} cross "
                                         "or touch): split it into simple polygons{}",
                                         x->first + 1, (x->first + 1) % k + 1, x->second + 1,
                                         (x->second + 1) % k + 1, where));
        }
    if (planar && isConvex2d(loc)) {
        const int id = scene.addPatch(poly, material, group);
        scene.patches[id].sourceLine = line;
        scene.patches[id].sourceFile = fileIndex;
        return;
    }
    if (!planar && !split.warnedNonPlanar) {
        warnInput(scene, fmt::format("{}:{}: polygon is not planar (deviation {:g} of its size, "
                                     "tolerance {:g}): split into triangles{}",
                                     file, line, planarityDeviation(poly) / diam,
                                     opts.planarityTolerance, where));
        split.warnedNonPlanar = true;
    }
    if (planar && split.concaveCount++ == 0) split.concaveLine = line;
    // Concave or non-planar: triangles with the original vertices.
    for (const auto& tri : triangulate2d(loc)) {
        std::vector<Vec3> tp{poly[tri[0]], poly[tri[1]], poly[tri[2]]};
        const double ta = polygonArea(tp);
        if (!(ta > opts.minRelativeArea * diam * diam)) continue;  // sliver of a fan
        const int id = scene.addPatch(std::move(tp), material, group);
        scene.patches[id].sourceLine = line;
        scene.patches[id].sourceFile = fileIndex;
    }
}

void warnConcaveSplits(Scene& scene, const std::string& file, const PolygonSplitLog& split) {
    if (split.concaveCount == 0) return;
    warnInput(scene, fmt::format(
                         "{}:{}: concave polygon split into triangles{}", file, split.concaveLine,
                         split.concaveCount > 1
                             ? fmt::format(" ({} concave polygons in the file)", split.concaveCount)
                             : std::string()));
}

}  // namespace hrad
