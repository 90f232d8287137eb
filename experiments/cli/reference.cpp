// `hrad reference` and `hrad sample-points`: Monte Carlo radiosity at given
// surface points, independent of every mesh, and a reproducible point set.
#include "commands.h"
#include "method_reference.h"

#include <hrad/core/error.h>
#include <hrad/core/log.h>
#include <hrad/core/obj_loader.h>
#include <hrad/core/output_dir.h>
#include <hrad/core/phase_timer.h>
#include <hrad/solvers/path_reference.h>

#include <tbb/global_control.h>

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

int runReference(ReferenceArgs& a) {
    setQuiet(a.run.quiet);
    std::unique_ptr<tbb::global_control> gc;
    a.run.threads = capThreads(a.run.threads, "--threads");
    if (a.run.threads > 0)
        gc = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                   a.run.threads);
    const SceneSource src = loadSceneSource(a.scene, a.load);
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
                    "through)")
        ->required();
    sub->add_option("--out", a->out,
                    "Output CSV: the input columns plus B_r,B_g,B_b,se_r,se_g,se_b (a meshed "
                    "reference adds cell_r,cell_g,cell_b,vertex_r,vertex_g,vertex_b; its se is 0)")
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
