// Every method gives the same answer with 1 and 2 threads and across runs:
// the radiosity arrays of mesh.vtp are identical bit for bit, and so is
// every value of stats.json except times, memory and the command line.
#include <hrad/core/builtin_scenes.h>
#include <hrad/core/vtk_io.h>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <cstring>
#include <fstream>

#include "cli_process.h"

namespace hrad::testing {
namespace {

/// stats.json without what may differ between runs: wall-clock times
/// ("phases", "time", "timings", "*seconds*"), peak
/// memory, the thread count, the command line and the output path.
nlohmann::json comparableStats(nlohmann::json j) {
    if (j.is_object()) {
        nlohmann::json out = nlohmann::json::object();
        for (auto it = j.begin(); it != j.end(); ++it) {
            const std::string& k = it.key();
            if (k == "phases" || k == "memory" || k == "peak_memory_bytes" || k == "threads" ||
                k == "command" || k == "output" || k == "out" ||
                k.find("time") != std::string::npos || k.find("timing") != std::string::npos ||
                k.find("seconds") != std::string::npos)
                continue;
            out[k] = comparableStats(it.value());
        }
        return out;
    }
    if (j.is_array())
        for (auto& e : j) e = comparableStats(e);
    return j;
}

struct RunResult {
    std::vector<DataArray> radiosity;  ///< cell and point "radiosity" (and bounds where present)
    nlohmann::json stats;
};

RunResult solveOnce(const fs::path& dir, const std::vector<std::string>& options, int threads,
                    const std::string& out, const std::string& scene = "cornell") {
    std::vector<std::string> args = {"solve", scene,       "--out",
                                     out,     "-q",        "--render",
                                     "none",  "--threads", std::to_string(threads)};
    args.insert(args.end(), options.begin(), options.end());
    std::string err;
    EXPECT_EQ(runHrad(dir, args, &err), 0) << err;
    RunResult r;
    const PolyData mesh = readVtp(dir / out / "mesh.vtp");
    for (const auto* arrays : {&mesh.cellData, &mesh.pointData})
        for (const DataArray& a : *arrays)
            if (a.name.rfind("radiosity", 0) == 0) r.radiosity.push_back(a);
    EXPECT_FALSE(r.radiosity.empty());
    // hierarchical-dm: the display mesh's final gather too.
    if (fs::exists(dir / out / "dm_mesh.vtp")) {
        const PolyData dm = readVtp(dir / out / "dm_mesh.vtp");
        for (const auto* arrays : {&dm.cellData, &dm.pointData})
            for (DataArray a : *arrays)
                if (a.name.rfind("radiosity", 0) == 0) {
                    a.name = "dm_mesh " + a.name;
                    r.radiosity.push_back(std::move(a));
                }
    }
    r.stats = comparableStats(nlohmann::json::parse(readBytes(dir / out / "stats.json")));
    return r;
}

void expectIdentical(const RunResult& a, const RunResult& b, const std::string& what) {
    ASSERT_EQ(a.radiosity.size(), b.radiosity.size()) << what;
    for (std::size_t i = 0; i < a.radiosity.size(); ++i) {
        const auto& x = a.radiosity[i].values;
        const auto& y = b.radiosity[i].values;
        ASSERT_EQ(x.size(), y.size()) << what << " " << a.radiosity[i].name;
        std::size_t differ = 0, first = x.size();
        for (std::size_t k = 0; k < x.size(); ++k)
            if (std::memcmp(&x[k], &y[k], sizeof(double)) != 0 && differ++ == 0) first = k;
        EXPECT_EQ(differ, 0u) << what << ": " << a.radiosity[i].name << " differs in " << differ
                              << " of " << x.size() << " values, first at " << first << " ("
                              << (first < x.size() ? x[first] : 0.0) << " vs "
                              << (first < x.size() ? y[first] : 0.0) << ")";
    }
    EXPECT_TRUE(a.stats == b.stats) << what << ", stats.json differs:\n"
                                    << nlohmann::json::diff(a.stats, b.stats).dump(1);
}

struct MethodCase {
    std::string name;
    std::vector<std::string> options;
};

class Determinism : public ::testing::TestWithParam<MethodCase> {};

TEST_P(Determinism, SameResultWithOneAndTwoThreadsAndAcrossRuns) {
    const fs::path dir = scratchFolder("hrad-test-determinism");
    const auto& c = GetParam();
    const RunResult one = solveOnce(dir, c.options, 1, "t1");
    const RunResult two = solveOnce(dir, c.options, 2, "t2");
    const RunResult again = solveOnce(dir, c.options, 2, "t2b");
    expectIdentical(one, two, c.name + ", 1 vs 2 threads");
    expectIdentical(two, again, c.name + ", two runs with 2 threads");
    fs::remove_all(dir);
}

// Small settings: each run takes well under a second.
const std::vector<std::string> kUniform = {"--method", "uniform",       "--elements-per-patch",
                                           "4",        "--shadow-rays", "4"};
std::vector<std::string> with(std::vector<std::string> base, std::vector<std::string> more) {
    base.insert(base.end(), more.begin(), more.end());
    return base;
}
const std::vector<std::string> kHierarchical = {"--method",
                                                "hierarchical",
                                                "--min-area-relative",
                                                "2e-3",
                                                "--max-passes",
                                                "3",
                                                "--shadow-rays",
                                                "4",
                                                "--bf-epsilon",
                                                "1e-3",
                                                "--bounds-epsilon",
                                                "1e-3",
                                                "--f-epsilon",
                                                "0.1"};

INSTANTIATE_TEST_SUITE_P(
    EveryMethod, Determinism,
    ::testing::Values(
        MethodCase{"uniform_direct", with(kUniform, {"--solver", "direct"})},
        MethodCase{"uniform_jacobi", with(kUniform, {"--solver", "jacobi"})},
        MethodCase{"uniform_gauss_seidel", with(kUniform, {"--solver", "gauss-seidel"})},
        MethodCase{"uniform_southwell", with(kUniform, {"--solver", "southwell"})},
        MethodCase{"uniform_hemicube",
                   with(kUniform, {"--form-factor", "hemicube", "--hemicube-resolution", "16"})},
        MethodCase{"progressive",
                   {"--method", "progressive", "--elements-per-patch", "4", "--shadow-rays", "4"}},
        MethodCase{"adaptive",
                   {"--method", "adaptive", "--max-elements", "300", "--max-passes", "3",
                    "--shadow-rays", "4"}},
        MethodCase{"hierarchical_f", with(kHierarchical, {"--oracle", "f"})},
        MethodCase{"hierarchical_bf", with(kHierarchical, {"--oracle", "bf"})},
        MethodCase{"hierarchical_bounds", with(kHierarchical, {"--oracle", "bounds"})},
        MethodCase{"hierarchical_dm",
                   {"--method", "hierarchical-dm", "--min-area-relative", "2e-3", "--max-passes",
                    "3", "--shadow-rays", "4", "--bounds-epsilon", "1e-3", "--dm-mesh-size", "0.1",
                    "--gather-rays", "16"}},
        MethodCase{"hierarchical_jacobi_conservative",
                   with(kHierarchical, {"--oracle", "bounds", "--bound-variant", "conservative",
                                        "--hierarchy-solver", "jacobi"})}),
    [](const ::testing::TestParamInfo<MethodCase>& info) { return info.param.name; });

/// `scene` as an OBJ file with one material per scene material.
void writeObj(const Scene& scene, const fs::path& dir, const std::string& name) {
    std::ofstream mtl(dir / (name + ".mtl"));
    for (const Material& m : scene.materials)
        mtl << fmt::format("newmtl {}\nKd {} {} {}\nKe {} {} {}\n", m.name, m.reflectance.x,
                           m.reflectance.y, m.reflectance.z, m.emission.x, m.emission.y,
                           m.emission.z);
    std::ofstream obj(dir / (name + ".obj"));
    obj << "mtllib " << name << ".mtl\n";
    std::size_t base = 1;
    for (const Patch& p : scene.patches) {
        for (const Vec3& v : p.vertices) obj << fmt::format("v {} {} {}\n", v.x, v.y, v.z);
        obj << "usemtl " << scene.materials[p.material].name << "\nf";
        for (std::size_t k = 0; k < p.vertices.size(); ++k) obj << ' ' << base + k;
        obj << '\n';
        base += p.vertices.size();
    }
}

TEST(Determinism, DisplayMeshOfAFurnishedRoom) {
    // Many boxes on one floor: segments of several emitter edges cross on
    // each receiver, and the display mesh is refined around them.
    const fs::path dir = scratchFolder("hrad-test-determinism");
    writeObj(roomWithBoxes(12), dir, "room");
    const std::vector<std::string> o = {"--method",
                                        "hierarchical-dm",
                                        "--min-area-relative",
                                        "5e-3",
                                        "--max-passes",
                                        "2",
                                        "--shadow-rays",
                                        "4",
                                        "--bounds-epsilon",
                                        "1e-2",
                                        "--dm-mesh-size",
                                        "0.05",
                                        "--gather-rays",
                                        "4"};
    const RunResult first = solveOnce(dir, o, 2, "a", "room.obj");
    const RunResult again = solveOnce(dir, o, 2, "b", "room.obj");
    const RunResult third = solveOnce(dir, o, 2, "c", "room.obj");
    const RunResult one = solveOnce(dir, o, 1, "d", "room.obj");
    expectIdentical(first, again, "room, two runs with 2 threads");
    expectIdentical(first, third, "room, three runs with 2 threads");
    expectIdentical(first, one, "room, 2 vs 1 threads");
    fs::remove_all(dir);
}

TEST(Determinism, ReferencePointsWithOneAndTwoThreadsAndAcrossRuns) {
    const fs::path dir = scratchFolder("hrad-test-determinism");
    std::string err;
    ASSERT_EQ(
        runHrad(dir, {"sample-points", "cornell", "--per-patch", "2", "--out", "pts.csv"}, &err), 0)
        << err;
    std::vector<std::string> csv;
    for (const char* t : {"1", "2", "2"}) {
        const std::string out = "ref" + std::to_string(csv.size()) + ".csv";
        ASSERT_EQ(
            runHrad(dir,
                    {"reference", "cornell", "--points", "pts.csv", "--out", out, "--min-paths",
                     "64", "--max-paths", "512", "--target-error", "0.05", "--threads", t, "-q"},
                    &err),
            0)
            << err;
        csv.push_back(readBytes(dir / out));
    }
    ASSERT_FALSE(csv[0].empty());
    EXPECT_EQ(csv[0], csv[1]) << "1 vs 2 threads";
    EXPECT_EQ(csv[1], csv[2]) << "two runs with 2 threads";
    fs::remove_all(dir);
}

}  // namespace
}  // namespace hrad::testing
