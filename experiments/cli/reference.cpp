// `hrad reference` and `hrad sample-points`: Monte Carlo radiosity at given
// surface points, independent of every mesh, and a reproducible point set.
#include "commands.h"

#include <hrad/core/error.h>
#include <hrad/core/log.h>
#include <hrad/core/output.h>
#include <hrad/solvers/path_reference.h>

#include <tbb/global_control.h>

#include <charconv>
#include <fstream>
#include <memory>
#include <sstream>

namespace hrad::cli {

namespace {

std::vector<std::string> splitCsvLine(const std::string& line) {
    std::vector<std::string> out;
    std::string cur;
    for (char c : line) {
        if (c == ',') {
            out.push_back(cur);
            cur.clear();
        } else if (c != '\r') {
            cur.push_back(c);
        }
    }
    out.push_back(cur);
    for (std::string& s : out) {
        const auto b = s.find_first_not_of(" \t"), e = s.find_last_not_of(" \t");
        s = b == std::string::npos ? "" : s.substr(b, e - b + 1);
    }
    return out;
}

}  // namespace

Csv readCsv(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw InputError(path, 0, "cannot read the points file");
    Csv csv;
    std::string line;
    int n = 0;
    while (std::getline(in, line)) {
        ++n;
        if (line.empty() || line[0] == '#') continue;
        auto cells = splitCsvLine(line);
        if (csv.header.empty()) {
            csv.header = std::move(cells);
            continue;
        }
        if (cells.size() != csv.header.size())
            throw InputError(
                path, n,
                fmt::format("{} columns, the header has {}", cells.size(), csv.header.size()));
        csv.rows.push_back(std::move(cells));
        csv.lines.push_back(n);
    }
    if (csv.header.empty()) throw InputError(path, 0, "empty points file: a header line is needed");
    return csv;
}

double csvNumber(const std::string& s, const std::string& file, int line, const std::string& col) {
    double v = 0;
    auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
    if (ec != std::errc() || p != s.data() + s.size() || !std::isfinite(v))
        throw InputError(file, line,
                         fmt::format("column '{}': '{}' is not a finite number", col, s));
    return v;
}

int Csv::column(const std::string& name, const std::string& file) const {
    for (std::size_t c = 0; c < header.size(); ++c)
        if (header[c] == name) return int(c);
    throw InputError(file, 1, fmt::format("the header has no column '{}'", name));
}

Command addReferenceCommand(CLI::App& app) {
    struct Args {
        std::string scene, points, out;
        PathReferenceOptions opts;
        RunOptions run;
    };
    auto a = std::make_shared<Args>();
    CLI::App* sub = app.add_subcommand(
        "reference",
        "Radiosity at surface points by Monte Carlo path tracing (diffuse, next-event estimation, "
        "Russian roulette): a mesh-independent reference with a standard error per point");
    sub->add_option("scene", a->scene, "Built-in scene name, .obj or .toml file")->required();
    sub->add_option("--points", a->points,
                    "CSV with a header and columns x,y,z,nx,ny,nz (extra columns are carried "
                    "through)")
        ->required();
    sub->add_option("--out", a->out,
                    "Output CSV: the input columns plus B_r,B_g,B_b,se_r,se_g,se_b")
        ->required();
    sub->add_option("--min-paths", a->opts.minPaths, "Paths per point before the target is checked")
        ->capture_default_str();
    sub->add_option("--max-paths", a->opts.maxPaths, "Most paths per point")->capture_default_str();
    sub->add_option("--target-error", a->opts.targetRelError,
                    "Stop a point when its standard error falls below this fraction of its "
                    "radiosity (luminance); 0 = exactly --min-paths paths")
        ->capture_default_str();
    sub->add_option("--seed", a->opts.seed, "Random seed")->capture_default_str();
    addRunOptions(*sub, a->run);
    return {sub, [a] {
                setQuiet(a->run.quiet);
                std::unique_ptr<tbb::global_control> gc;
                if (a->run.threads > 0)
                    gc = std::make_unique<tbb::global_control>(
                        tbb::global_control::max_allowed_parallelism, a->run.threads);
                const SceneSource src = loadSceneSource(a->scene);
                const Csv csv = readCsv(a->points);
                int col[6];
                const char* names[6] = {"x", "y", "z", "nx", "ny", "nz"};
                for (int k = 0; k < 6; ++k) {
                    col[k] = -1;
                    for (std::size_t c = 0; c < csv.header.size(); ++c)
                        if (csv.header[c] == names[k]) col[k] = int(c);
                    if (col[k] < 0)
                        throw InputError(a->points, 1,
                                         fmt::format("the header has no column '{}'", names[k]));
                }
                std::vector<SurfacePoint> pts;
                for (std::size_t r = 0; r < csv.rows.size(); ++r) {
                    double v[6];
                    for (int k = 0; k < 6; ++k)
                        v[k] = csvNumber(csv.rows[r][col[k]], a->points, csv.lines[r], names[k]);
                    const Vec3 n(v[3], v[4], v[5]);
                    if (glm::length(n) == 0)
                        throw InputError(a->points, csv.lines[r], "the normal is zero");
                    const Vec3 x(v[0], v[1], v[2]), nn = glm::normalize(n);
                    const int patch = findPatch(src.scene, x, nn);
                    if (patch < 0)
                        throw InputError(a->points, csv.lines[r],
                                         "the point lies on no patch of the scene (position and "
                                         "normal must match a surface)");
                    pts.push_back({x, nn, patch});
                }
                const Visibility vis(src.scene);
                PhaseTimer timer;
                timer.start("path tracing");
                const auto est = pathTraceRadiosity(src.scene, vis, pts, a->opts);
                timer.stop();
                std::ostringstream out;
                out.precision(9);
                for (const auto& h : csv.header) out << h << ',';
                out << "B_r,B_g,B_b,se_r,se_g,se_b\n";
                std::uint64_t paths = 0;
                for (std::size_t r = 0; r < csv.rows.size(); ++r) {
                    for (const auto& c : csv.rows[r]) out << c << ',';
                    const auto& e = est[r];
                    out << e.radiosity.x << ',' << e.radiosity.y << ',' << e.radiosity.z << ','
                        << e.standardError.x << ',' << e.standardError.y << ',' << e.standardError.z
                        << '\n';
                    paths += e.paths;
                }
                writeTextFile(a->out, out.str());
                std::printf("reference: %zu points, %llu paths, %llu rays, %.2f s -> %s\n",
                            pts.size(), static_cast<unsigned long long>(paths),
                            static_cast<unsigned long long>(vis.raysCast()),
                            timer.seconds("path tracing"), a->out.c_str());
                return 0;
            }};
}

Command addSamplePointsCommand(CLI::App& app) {
    struct Args {
        std::string scene, out;
        int perPatch = 16;
        std::uint64_t seed = 1;
    };
    auto a = std::make_shared<Args>();
    CLI::App* sub = app.add_subcommand(
        "sample-points", "Write a reproducible set of stratified points on every patch (CSV)");
    sub->add_option("scene", a->scene, "Built-in scene name, .obj or .toml file")->required();
    sub->add_option("--per-patch", a->perPatch, "Points per patch")
        ->check(CLI::PositiveNumber)
        ->capture_default_str();
    sub->add_option("--seed", a->seed, "Random seed")->capture_default_str();
    sub->add_option("--out", a->out, "Output CSV (x,y,z,nx,ny,nz,patch_id)")->required();
    return {sub, [a] {
                const SceneSource src = loadSceneSource(a->scene);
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
