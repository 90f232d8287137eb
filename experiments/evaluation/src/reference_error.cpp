#include <hrad/core/error.h>
#include <hrad/core/lagrange_field.h>
#include <hrad/core/log.h>
#include <hrad/core/segment_distance.h>
#include <hrad/discontinuity/discontinuity.h>
#include <hrad/evaluation/error_metrics.h>
#include <hrad/evaluation/reference_error.h>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace hrad::evaluation {
using namespace hrad::dm;
using namespace hrad::solvers;

namespace {

/// The norms as JSON; an undefined norm (null) is a warning naming `what`.
nlohmann::json checked(const ErrorReport& e, const std::string& file, const char* what) {
    if (!e.defined())
        log().warn(
            "reference {}: the {} error is undefined (null in stats.json) for some norms: the "
            "reference is zero at every point compared, or a value is not finite",
            file, what);
    return e.toJson();
}

/// The norms over the points where `keep` is set; norms are null without points.
nlohmann::json errorsWhere(const std::vector<Color>& values, const std::vector<Color>& ref,
                           const std::vector<char>& keep, const std::string& file,
                           const char* what) {
    std::vector<Color> v, r;
    for (std::size_t i = 0; i < values.size(); ++i)
        if (keep[i]) {
            v.push_back(values[i]);
            r.push_back(ref[i]);
        }
    if (!v.empty()) return checked(relativeErrors(v, r), file, what);
    return {{"points", 0},  {"luminance", nullptr}, {"rgb", nullptr},
            {"r", nullptr}, {"g", nullptr},         {"b", nullptr}};
}

}  // namespace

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
        for (const DiscontinuitySegment& s : set.perPatch[p])
            d[i] = std::min(d[i], segmentDistance(points[i].position, s.a3, s.b3));
    }
    return d;
}

std::vector<Color> basisFieldAt(const Scene& scene, const LagrangeMesh& basis,
                                const std::vector<SurfacePoint>& points) {
    const LagrangeField field(scene, basis);
    std::vector<Color> v;
    v.reserve(points.size());
    for (const SurfacePoint& p : points)
        v.push_back(field
                        .radiosity(p.patch,
                                   scene.patches[std::size_t(p.patch)].frame.toLocal(p.position))
                        .value_or(Color(0.0)));
    return v;
}

nlohmann::json compareWithReference(const Scene& scene, const MeshSolution& sol,
                                    const ReferenceInput& in, double boundaryRel, OutputDir& out,
                                    const LagrangeMesh* basis) {
    const PointValues v = evaluateAt(scene, sol, in.points);
    const std::size_t n = in.points.size();
    const std::vector<Color> field = basis ? basisFieldAt(scene, *basis, in.points)
                                           : std::vector<Color>();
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
           "boundary_distance,near_boundary";
    pts << (basis ? ",basis_r,basis_g,basis_b\n" : "\n");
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
        pts << ',' << int(near[i]);
        if (basis) pts << ',' << field[i].x << ',' << field[i].y << ',' << field[i].z;
        pts << '\n';
    }
    writeTextFile(out.file("points.csv"), pts.str());
    nlohmann::json j = {
        {"file", in.file},
        {"cell", checked(relativeErrors(v.cell, in.values), in.file, "cell")},
        {"vertex", checked(relativeErrors(v.vertex, in.values), in.file, "vertex")},
        // Emitters' radiosity is mostly their own emission; without them the
        // norms measure the transport alone.
        {"cell_non_emitting",
         checked(relativeErrors(v.cell, in.values, reflecting), in.file, "cell_non_emitting")},
        {"vertex_non_emitting",
         checked(relativeErrors(v.vertex, in.values, reflecting), in.file, "vertex_non_emitting")}};
    if (basis) {
        j["basis"] = checked(relativeErrors(field, in.values), in.file, "basis");
        j["basis_non_emitting"] =
            checked(relativeErrors(field, in.values, reflecting), in.file, "basis_non_emitting");
    }
    if (boundaryRel > 0) {
        j["near_boundaries"] = {
            {"distance_relative", boundaryRel},
            {"distance", maxDist},
            {"segments", counts.byOrder[0] + counts.byOrder[1] + counts.byOrder[2]},
            {"segments_by_order", {counts.byOrder[0], counts.byOrder[1], counts.byOrder[2]}},
            {"points", std::count(near.begin(), near.end(), 1)}};
        j["cell_near_boundaries"] =
            errorsWhere(v.cell, in.values, near, in.file, "cell_near_boundaries");
        j["vertex_near_boundaries"] =
            errorsWhere(v.vertex, in.values, near, in.file, "vertex_near_boundaries");
        if (basis)
            j["basis_near_boundaries"] =
                errorsWhere(field, in.values, near, in.file, "basis_near_boundaries");
    }
    if (!in.method.is_null()) j["method_reference"] = in.method;
    return j;
}

}  // namespace hrad::evaluation
