// `hrad reference` and `hrad sample-points`: Monte Carlo radiosity at given
// surface points, independent of every mesh, and a reproducible point set.
#include "commands.h"
#include "method_reference.h"
#include "solution_image.h"

#include <hrad/core/error.h>
#include <hrad/core/log.h>
#include <hrad/core/obj_loader.h>
#include <hrad/core/output_dir.h>
#include <hrad/core/phase_timer.h>
#include <hrad/core/render.h>
#include <hrad/solvers/path_reference.h>

#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <memory>
#include <optional>
#include <sstream>

namespace hrad::cli {
using namespace hrad::evaluation;
using namespace hrad::solvers;

namespace {

struct ReferenceArgs {
    std::string scene, points, out;
    std::string image;  ///< WxH: the scene camera's pixel centres instead of --points
    SceneLoadOptions load;
    std::string method = "path";
    std::string sample = "smooth";
    PathReferenceOptions opts;
    RunOptions run;
    CacheOptions cache;
};

/// The input table with `extra` columns appended to every row.
std::string csvWithColumns(const Csv& csv, const std::string& header,
                           const std::function<void(std::ostream&, std::size_t)>& row) {
    std::ostringstream out;
    out.precision(9);
    for (const auto& h : csv.header) out << h << ',';
    out << header << '\n';
    for (std::size_t r = 0; r < csv.rows.size(); ++r) {
        for (const auto& c : csv.rows[r]) out << c << ',';
        row(out, r);
        out << '\n';
    }
    return out.str();
}

/// The surface points that the scene camera sees at its pixel centres, as
/// `hrad solve --spp 1` samples them: render() with a shade that returns
/// the hit point (and, in a second pass, the patch + 1, 0 where a ray leaves
/// the scene), so the points are exactly the renderer's.
struct PixelPoints {
    int width = 0, height = 0;
    std::vector<int> pixel;  ///< y * width + x of each point
    std::vector<SurfacePoint> points;
};

/// `x` moved `margin` towards the patch's centroid if it lies closer than
/// that to the patch's boundary: a ray from a point on an edge (a pixel
/// centre on a crease, as symmetric views give) would pass through the
/// neighbouring patch's edge and miss it.
Vec3 insidePatch(const Patch& patch, Vec3 x, double margin) {
    const Vec2 q = patch.frame.toLocal(x);
    double d = kInf;
    for (std::size_t k = 0; k < patch.local.size(); ++k) {
        const Vec2 a = patch.local[k], b = patch.local[(k + 1) % patch.local.size()];
        const Vec2 ab = b - a;
        const double t = std::clamp(glm::dot(q - a, ab) / std::max(glm::dot(ab, ab), 1e-300),
                                    0.0, 1.0);
        d = std::min(d, glm::length(q - (a + t * ab)));
    }
    if (d >= margin) return x;
    const Vec3 c = patch.centroid - x;
    const double len = glm::length(c);
    return len > margin ? x + (margin / len) * c : patch.centroid;
}

PixelPoints pixelPoints(const Scene& scene, const Visibility& vis, const std::string& resolution) {
    const Camera cam = solutionCamera(scene, resolution);
    const Image where = renderImage(vis, cam, [](int, Vec3 x) { return Color(x); }, 1);
    const Image which = renderImage(
        vis, cam, [](int patch, Vec3) { return Color(double(patch) + 1.0, 0.0, 0.0); }, 1);
    PixelPoints pp;
    pp.width = cam.width;
    pp.height = cam.height;
    for (std::size_t i = 0; i < which.pixels.size(); ++i) {
        const int patch = int(std::lround(which.pixels[i].x)) - 1;
        if (patch < 0 || std::size_t(patch) >= scene.patches.size()) continue;
        Vec3 n = scene.patches[std::size_t(patch)].normal();
        // A patch seen from behind is a two-sided one (render() passes
        // one-sided backs through): its radiosity is that of the side seen.
        if (glm::dot(n, cam.position - where.pixels[i]) < 0.0) n = -n;
        pp.pixel.push_back(int(i));
        pp.points.push_back({insidePatch(scene.patches[std::size_t(patch)], where.pixels[i],
                                         1e-4 * scene.diameter()),
                             n, patch});
    }
    return pp;
}

/// `hrad reference --image WxH`: path-traced radiance B / pi at each pixel
/// centre, as a linear image (--out, .pfm or .exr) and a table of the
/// pixels (--out with .csv: px, py, the point, patch_id, B and se).
int runImageReference(ReferenceArgs& a, const Scene& scene, const Visibility& vis) {
    const std::filesystem::path out(a.out);
    const std::string ext = out.extension().string();
    if (ext != ".pfm" && ext != ".exr")
        throw Error(fmt::format("--out {}: with --image, a .pfm or .exr image", a.out));
    PhaseTimer timer;
    timer.start("path tracing");
    const PixelPoints pp = pixelPoints(scene, vis, a.image);
    const auto est = pathTraceRadiosity(scene, vis, pp.points, a.opts);
    timer.stop();
    Image img(pp.width, pp.height);
    std::ostringstream csv;
    csv.precision(9);
    csv << "px,py,x,y,z,nx,ny,nz,patch_id,B_r,B_g,B_b,se_r,se_g,se_b\n";
    std::uint64_t paths = 0;
    for (std::size_t k = 0; k < pp.points.size(); ++k) {
        const int i = pp.pixel[k];
        img.pixels[std::size_t(i)] = est[k].radiosity * kInvPi;
        const SurfacePoint& p = pp.points[k];
        const PointEstimate& e = est[k];
        csv << i % pp.width << ',' << i / pp.width << ',' << p.position.x << ',' << p.position.y
            << ',' << p.position.z << ',' << p.normal.x << ',' << p.normal.y << ',' << p.normal.z
            << ',' << p.patch << ',' << e.radiosity.x << ',' << e.radiosity.y << ','
            << e.radiosity.z << ',' << e.standardError.x << ',' << e.standardError.y << ','
            << e.standardError.z << '\n';
        paths += std::uint64_t(e.paths);
    }
    if (ext == ".pfm")
        writePfm(out, img);
    else
        writeExr(out, img, {{"hrad:units", "radiance (linear RGB, B/pi), path-traced"}});
    std::filesystem::path table = out;
    table.replace_extension(".csv");
    writeTextFile(table.string(), csv.str());
    std::printf("reference: %d x %d image, %zu pixels on surfaces, %llu paths, %.2f s -> %s, %s\n",
                pp.width, pp.height, pp.points.size(), static_cast<unsigned long long>(paths),
                timer.seconds("path tracing"), a.out.c_str(), table.string().c_str());
    return 0;
}

int runReference(ReferenceArgs& a) {
    setQuiet(a.run.quiet);
    std::unique_ptr<tbb::global_control> gc;
    a.run.threads = capThreads(a.run.threads, "--threads");
    if (a.run.threads > 0)
        gc = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                   a.run.threads);
    const SceneSource src = loadSceneSource(a.scene, a.load);
    if (a.points.empty() == a.image.empty())
        throw Error(a.image.empty() ? "--points or --image: one of them is required"
                                    : "--image: not with --points (the pixels are the points)");
    if (!a.image.empty()) {
        if (a.method != "path")
            throw Error(fmt::format("--image: path tracing only, not --method {}", a.method));
        const Visibility vis(src.scene);
        return runImageReference(a, src.scene, vis);
    }
    std::optional<MethodReference> spec;
    if (a.method != "path") spec = parseMethodReference(a.method, "--method");
    const Csv csv = readCsv(a.points);
    const std::vector<SurfacePoint> pts = readSurfacePoints(csv, a.points, src.scene);
    if (pts.empty()) throw InputError(a.points, csv.headerLine, "a header and no rows: no points");
    const Visibility vis(src.scene);
    PhaseTimer timer;

    if (spec) {
        // A meshed solution: its values at the points, exact for that mesh (se = 0).
        timer.start("reference");
        spec->options.threads = a.run.threads;
        const ReferenceSolution ref = solveReference(*spec, src.scene, vis, a.cache);
        const PointValues v = evaluateAt(src.scene, ref.solution, pts);
        timer.stop();
        const auto& b = a.sample == "smooth" ? v.vertex : v.cell;
        writeTextFile(a.out,
                      csvWithColumns(csv,
                                     "B_r,B_g,B_b,se_r,se_g,se_b,cell_r,cell_g,cell_b,vertex_r,"
                                     "vertex_g,vertex_b",
                                     [&](std::ostream& o, std::size_t r) {
                                         o << b[r].x << ',' << b[r].y << ',' << b[r].z << ",0,0,0,"
                                           << v.cell[r].x << ',' << v.cell[r].y << ','
                                           << v.cell[r].z << ',' << v.vertex[r].x << ','
                                           << v.vertex[r].y << ',' << v.vertex[r].z;
                                     }));
        std::printf(
            "reference: %zu points from %s (%zu elements, %s), %.2f s -> %s\n", pts.size(),
            a.method.c_str(), ref.solution.size(),
            ref.fromCache ? ("loaded from the cache " + ref.file.string()).c_str() : "solved",
            timer.seconds("reference"), a.out.c_str());
        return 0;
    }

    timer.start("path tracing");
    const auto est = pathTraceRadiosity(src.scene, vis, pts, a.opts);
    timer.stop();
    std::uint64_t paths = 0;
    for (const auto& e : est) paths += std::uint64_t(e.paths);
    writeTextFile(a.out, csvWithColumns(csv, "B_r,B_g,B_b,se_r,se_g,se_b",
                                        [&](std::ostream& o, std::size_t r) {
                                            const auto& e = est[r];
                                            o << e.radiosity.x << ',' << e.radiosity.y << ','
                                              << e.radiosity.z << ',' << e.standardError.x << ','
                                              << e.standardError.y << ',' << e.standardError.z;
                                        }));
    std::printf("reference: %zu points, %llu paths, %llu rays, %.2f s -> %s\n", pts.size(),
                static_cast<unsigned long long>(paths),
                static_cast<unsigned long long>(vis.raysCast()), timer.seconds("path tracing"),
                a.out.c_str());
    return 0;
}

}  // namespace

Command addReferenceCommand(CLI::App& app) {
    auto a = std::make_shared<ReferenceArgs>();
    CLI::App* sub = app.add_subcommand(
        "reference",
        "Radiosity at surface points by Monte Carlo path tracing (diffuse, next-event estimation, "
        "Russian roulette): a mesh-independent reference with a standard error per point; or "
        "the values of a fine meshed solution (--method uniform:...), cached on disk");
    sub->add_option("scene", a->scene, "Built-in scene name, .obj, .mgf or .toml file")->required();
    addSceneLoadOptions(*sub, a->load);
    sub->add_option("--points", a->points,
                    "CSV with a header and columns x,y,z,nx,ny,nz (extra columns are carried "
                    "through); this or --image");
    sub->add_option("--image", a->image,
                    "WIDTHxHEIGHT or N: instead of --points, the surface points the scene's "
                    "camera sees at its pixel centres (as `hrad solve --resolution WxH --spp 1` "
                    "renders them); --out is then a linear image (.pfm or .exr) of path-traced "
                    "radiance B/pi, black where a ray leaves the scene, for `hrad solve "
                    "--reference-image`, and OUT with .csv the pixels (px,py,x,y,z,nx,ny,nz,"
                    "patch_id,B_r,B_g,B_b,se_r,se_g,se_b)")
        ->check(kResolution);
    sub->add_option("--out", a->out,
                    "Output CSV: the input columns plus B_r,B_g,B_b,se_r,se_g,se_b (a meshed "
                    "reference adds cell_r,cell_g,cell_b,vertex_r,vertex_g,vertex_b; its se is 0); "
                    "with --image, the image")
        ->required();
    sub->add_option("--method", a->method,
                    "path (Monte Carlo path tracing), or a meshed reference METHOD[:N] or "
                    "METHOD:KEY=VALUE,... (e.g. uniform:max-edge-relative=0.01) with method "
                    "options by their long names, the others at their defaults")
        ->capture_default_str();
    sub->add_option("--sample", a->sample,
                    "Meshed reference: B is the vertex reconstruction (smooth) or the element "
                    "value (flat)")
        ->check(CLI::IsMember({"smooth", "flat"}))
        ->capture_default_str();
    addPathReferenceOptions(*sub, a->opts);
    addRunOptions(*sub, a->run);
    addCacheOptions(*sub, a->cache);
    return {sub, [a] { return runReference(*a); }};
}

Command addSamplePointsCommand(CLI::App& app) {
    struct Args {
        std::string scene, out;
        SceneLoadOptions load;
        int perPatch = 16;
        std::uint64_t seed = 1;
    };
    auto a = std::make_shared<Args>();
    CLI::App* sub = app.add_subcommand(
        "sample-points", "Write a reproducible set of stratified points on every patch (CSV)");
    sub->add_option("scene", a->scene, "Built-in scene name, .obj, .mgf or .toml file")->required();
    addSceneLoadOptions(*sub, a->load);
    sub->add_option("--per-patch", a->perPatch, "Points per patch")
        ->check(positiveNumber())
        ->capture_default_str();
    sub->add_option("--seed", a->seed, "Random seed")->capture_default_str();
    sub->add_option("--out", a->out, "Output CSV (x,y,z,nx,ny,nz,patch_id)")->required();
    return {sub, [a] {
                const SceneSource src = loadSceneSource(a->scene, a->load);
                const auto pts = samplePatchPoints(src.scene, a->perPatch, a->seed);
                std::ostringstream out;
                out.precision(12);
                out << "x,y,z,nx,ny,nz,patch_id\n";
                for (const auto& p : pts)
                    out << p.position.x << ',' << p.position.y << ',' << p.position.z << ','
                        << p.normal.x << ',' << p.normal.y << ',' << p.normal.z << ',' << p.patch
                        << '\n';
                writeTextFile(a->out, out.str());
                std::printf("sample-points: %zu points on %zu patches -> %s\n", pts.size(),
                            src.scene.patches.size(), a->out.c_str());
                return 0;
            }};
}

}  // namespace hrad::cli
