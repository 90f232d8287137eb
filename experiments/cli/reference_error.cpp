#include "reference_error.h"

#include <hrad/core/error.h>
#include <hrad/core/error_metrics.h>
#include <hrad/core/log.h>
#include <hrad/discontinuity/discontinuity.h>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace hrad::cli {

namespace {

/// The norms over the points where `keep` is set; norms are null without points.
nlohmann::json errorsWhere(const std::vector<Color>& values, const std::vector<Color>& ref,
                           const std::vector<char>& keep) {
    std::vector<Color> v, r;
    for (std::size_t i = 0; i < values.size(); ++i)
        if (keep[i]) {
            v.push_back(values[i]);
            r.push_back(ref[i]);
        }
    if (!v.empty()) return relativeErrors(v, r).toJson();
    return {{"points", 0},  {"luminance", nullptr}, {"rgb", nullptr},
            {"r", nullptr}, {"g", nullptr},         {"b", nullptr}};
}

}  // namespace

ReferenceInput referenceFromCsv(const Scene& scene, const std::string& file) {
    const Csv csv = readCsv(file);
    ReferenceInput in;
    in.file = file;
    in.points = readSurfacePoints(csv, file, scene);
    const char* names[3] = {"B_r", "B_g", "B_b"};
    int col[3];
    for (int k = 0; k < 3; ++k) col[k] = csv.column(names[k], file);
    for (std::size_t r = 0; r < csv.rows.size(); ++r) {
        double v[3];
        for (int k = 0; k < 3; ++k)
            v[k] = csvNumber(csv.rows[r][col[k]], file, csv.lines[r], names[k]);
        in.values.emplace_back(v[0], v[1], v[2]);
    }
    return in;
}

ReferenceInput referenceFromMethod(const Scene& scene, const Visibility& vis,
                                   const std::string& spec, const std::string& pointsFile,
                                   const CacheOptions& cache, int threads) {
    MethodReference ref = parseMethodReference(spec, "--reference");
    ref.options.threads = threads;
    ReferenceInput in;
    in.file = spec;
    in.points = pointsFile.empty() ? samplePatchPoints(scene, 16, 1)
                                   : readSurfacePoints(readCsv(pointsFile), pointsFile, scene);
    const ReferenceSolution sol = solveReference(ref, scene, vis, cache);
    in.values = evaluateAt(scene, sol.solution, in.points).vertex;
    in.method = sol.toJson();
    in.method["spec"] = spec;
    in.method["points"] = pointsFile.empty() ? "16 per patch, seed 1" : pointsFile;
    return in;
}

std::vector<double> boundaryDistances(const Scene& scene, const std::vector<SurfacePoint>& points,
                                      BoundaryCounts* counts) {
    const DiscontinuitySet set = computeDiscontinuities(scene);
    if (counts) {
        *counts = {};
        for (const auto& segs : set.perPatch)
            for (const DiscontinuitySegment& s : segs) ++counts->byOrder[std::clamp(s.order, 0, 2)];
    }
    std::vector<double> d(points.size(), kInf);
    for (std::size_t i = 0; i < points.size(); ++i) {
        const int p = points[i].patch;
        if (p < 0 || std::size_t(p) >= set.perPatch.size()) continue;
        for (const DiscontinuitySegment& s : set.perPatch[p]) {
            const Vec3 ab = s.b3 - s.a3, ap = points[i].position - s.a3;
            const double len2 = glm::dot(ab, ab);
            const double t = len2 > 0 ? std::clamp(glm::dot(ap, ab) / len2, 0.0, 1.0) : 0.0;
            d[i] = std::min(d[i], glm::length(ap - t * ab));
        }
    }
    return d;
}

nlohmann::json compareWithReference(const Scene& scene, const MeshSolution& sol,
                                    const ReferenceInput& in, double boundaryRel, OutputDir& out) {
    const PointValues v = evaluateAt(scene, sol, in.points);
    const std::size_t n = in.points.size();
    std::vector<double> reflecting(n);  ///< weight 1 on non-emitting patches
    for (std::size_t i = 0; i < n; ++i)
        reflecting[i] = scene.material(scene.patches[in.points[i].patch]).isEmitter() ? 0.0 : 1.0;

    std::vector<double> dist(n, kInf);
    std::vector<char> near(n, 0);
    BoundaryCounts counts;
    const double maxDist = boundaryRel * scene.diameter();
    if (boundaryRel > 0) {
        dist = boundaryDistances(scene, in.points, &counts);
        for (std::size_t i = 0; i < n; ++i) near[i] = dist[i] <= maxDist;
    }

    std::ostringstream pts;
    pts.precision(9);
    pts << "x,y,z,patch_id,ref_r,ref_g,ref_b,cell_r,cell_g,cell_b,vertex_r,vertex_g,vertex_b,"
           "boundary_distance,near_boundary\n";
    for (std::size_t i = 0; i < n; ++i) {
        const Vec3& x = in.points[i].position;
        const Color &a = in.values[i], &b = v.cell[i], &c = v.vertex[i];
        pts << x.x << ',' << x.y << ',' << x.z << ',' << in.points[i].patch << ',' << a.x << ','
            << a.y << ',' << a.z << ',' << b.x << ',' << b.y << ',' << b.z << ',' << c.x << ','
            << c.y << ',' << c.z << ',';
        if (std::isfinite(dist[i]))
            pts << dist[i];
        else
            pts << "inf";
        pts << ',' << int(near[i]) << '\n';
    }
    writeTextFile(out.file("points.csv"), pts.str());
    nlohmann::json j = {
        {"file", in.file},
        {"cell", relativeErrors(v.cell, in.values).toJson()},
        {"vertex", relativeErrors(v.vertex, in.values).toJson()},
        // Emitters' radiosity is mostly their own emission; without them the
        // norms measure the transport alone.
        {"cell_non_emitting", relativeErrors(v.cell, in.values, reflecting).toJson()},
        {"vertex_non_emitting", relativeErrors(v.vertex, in.values, reflecting).toJson()}};
    if (boundaryRel > 0) {
        j["near_boundaries"] = {
            {"distance_relative", boundaryRel},
            {"distance", maxDist},
            {"segments", counts.byOrder[0] + counts.byOrder[1] + counts.byOrder[2]},
            {"segments_by_order", {counts.byOrder[0], counts.byOrder[1], counts.byOrder[2]}},
            {"points", std::count(near.begin(), near.end(), 1)}};
        j["cell_near_boundaries"] = errorsWhere(v.cell, in.values, near);
        j["vertex_near_boundaries"] = errorsWhere(v.vertex, in.values, near);
    }
    if (!in.method.is_null()) j["method_reference"] = in.method;
    return j;
}

}  // namespace hrad::cli
