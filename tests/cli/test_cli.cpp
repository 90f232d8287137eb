// The `hrad` executable end to end: exit codes, error messages, atomic output
// folders, stats.json, and the furnace answer E / (1 - rho).
#include <hrad/core/image.h>
#include <hrad/core/vtk_io.h>

#include <gtest/gtest.h>

#include "../bad_input.h"

#include <sys/wait.h>
#include <unistd.h>
#include <nlohmann/json.hpp>
#include "cli_fixture.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace hrad {
namespace {

namespace fs = std::filesystem;

using hrad::testing::quote;
using hrad::testing::readText;

/// A scratch folder per test; `run` executes hrad inside it.
class Cli : public hrad::testing::CliFixture {};

std::string bad(const std::string& name) {
    return std::string(HRAD_TEST_DATA) + "/bad/" + name;
}

using hrad::testing::expectedMessage;

const DataArray* findArray(const std::vector<DataArray>& arrays, const std::string& name) {
    for (const DataArray& a : arrays)
        if (a.name == name) return &a;
    return nullptr;
}

TEST_F(Cli, HelpDocumentsCommandsAndOptions) {
    Result r = run("--help");
    EXPECT_EQ(r.rc, 0);
    for (const char* s : {"solve", "compare", "info", "Exit codes"})
        EXPECT_NE(r.out.find(s), std::string::npos) << s;

    r = run("solve --help");
    EXPECT_EQ(r.rc, 0);
    for (const char* s : {"--method",
                          "=hierarchical",
                          "--out",
                          "--render",
                          "=smooth",
                          "--resolution",
                          "--spp",
                          "--pvd-every",
                          "--threads",
                          "--quiet",
                          "--elements-per-patch",
                          "--form-factor",
                          "=quadrature",
                          "--solver",
                          "=gauss-seidel",
                          "--tolerance",
                          "--shadow-rays",
                          "=16",
                          "--pfm",
                          "--exposure",
                          "stats.json"})
        EXPECT_NE(r.out.find(s), std::string::npos) << s;
    EXPECT_EQ(run("--version").rc, 0);
}

TEST_F(Cli, UsageErrorsExitWithTwo) {
    for (const char* args :
         {"", "solve", "bogus-command", "solve furnace --method bogus", "solve furnace --spp 0",
          "solve furnace --no-such-option", "solve furnace --resolution 12y",
          "solve furnace --render fancy", "info"}) {
        const Result r = run(std::string(args) + " --out out");
        EXPECT_EQ(r.rc, 2) << args << "\n" << r.err;
        EXPECT_FALSE(r.err.empty()) << args;
    }
    EXPECT_TRUE(entries().empty());
}

TEST_F(Cli, EveryBadInputFailsWithItsMessageAndWritesNothing) {
    EXPECT_GE(expectCorpusFails("bad", {".obj", ".toml"}, "ok_scene.obj"), 10u);
}

TEST_F(Cli, ErrorNamesFileAndLine) {
    const Result r = run("solve " + quote(bad("obj_index_out_of_range.obj")) + " --out out");
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find("obj_index_out_of_range.obj:8: "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("out of range"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "out"));
}

TEST_F(Cli, MissingFileAndUnknownScene) {
    Result r = run("solve /nonexistent/scene.obj --out out");
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find("/nonexistent/scene.obj"), std::string::npos) << r.err;
    r = run("solve no-such-builtin --out out");
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find("no-such-builtin"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("cornell"), std::string::npos) << r.err;  // lists the built-ins
    r = run("info /nonexistent/scene.toml");
    EXPECT_EQ(r.rc, 1);
    EXPECT_TRUE(entries().empty());
}

TEST_F(Cli, FailureDuringTheRunLeavesNoOutput) {
    // The memory limit refuses the form-factor matrix after the output folder
    // was opened: the staging folder must disappear.
    const Result r = run("solve furnace --method uniform --max-memory 1e-9 --out out -q");
    EXPECT_EQ(r.rc, 1);
    EXPECT_EQ(r.err.rfind("hrad: error: ", 0), 0u) << r.err;
    EXPECT_NE(r.err.find("memory"), std::string::npos) << r.err;
    EXPECT_TRUE(entries().empty());
}

TEST_F(Cli, FurnaceGivesEOverOneMinusRho) {
    const Result r =
        run("solve furnace --method uniform --out out/furnace --resolution 24x16 --spp 1 --pfm");
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.out.find("uniform"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("output: out/furnace"), std::string::npos) << r.out;
    EXPECT_NE(r.err.find("hrad: info:"), std::string::npos);  // progress without --quiet

    const fs::path out = dir / "out" / "furnace";
    for (const char* f : {"mesh.vtp", "stats.json", "image.png", "image.exr", "image.pfm"})
        EXPECT_TRUE(fs::is_regular_file(out / f)) << f;
    // Nothing else beside the folder: no staging left.
    EXPECT_EQ(std::distance(fs::directory_iterator(dir / "out"), fs::directory_iterator()), 1);

    const auto stats = nlohmann::json::parse(readText(out / "stats.json"));
    for (const char* k :
         {"version", "method", "scene", "elements", "vertices", "rays_total", "phases",
          "peak_memory_bytes", "threads", "options", "output", "residual", "energy"})
        EXPECT_TRUE(stats.contains(k)) << k;
    EXPECT_EQ(stats["method"], "uniform");
    EXPECT_EQ(stats["scene"]["patches"], 6);
    EXPECT_EQ(stats["scene"]["emitters"], 6);
    EXPECT_NEAR(stats["scene"]["diameter"].get<double>(), std::sqrt(3.0), 1e-12);
    for (const char* k : {"load", "visibility", "solve", "output", "render", "total"})
        EXPECT_TRUE(stats["phases"].contains(k)) << k;
    EXPECT_GT(stats["peak_memory_bytes"].get<double>(), 0);
    EXPECT_GE(stats["threads"].get<int>(), 1);
    EXPECT_EQ(stats["options"]["method"]["value"], "uniform");
    EXPECT_EQ(stats["options"]["method"]["source"], "command line");
    EXPECT_EQ(stats["options"]["spp"]["value"], 1);
    EXPECT_EQ(stats["options"]["render"]["source"], "default");
    EXPECT_LT(stats["residual"].get<double>(), 1e-5);

    // B = E / (1 - rho) = 1 / (1 - 0.5) everywhere (E = pi * Le, Le = 1/pi).
    const PolyData mesh = readVtp(out / "mesh.vtp");
    ASSERT_EQ(mesh.cellCount(), stats["elements"].get<std::size_t>());
    const DataArray* b = findArray(mesh.cellData, "radiosity");
    ASSERT_NE(b, nullptr);
    for (double v : b->values) EXPECT_NEAR(v, 2.0, 2e-3);
    const DataArray* pb = findArray(mesh.pointData, "radiosity");
    ASSERT_NE(pb, nullptr);
    for (double v : pb->values) EXPECT_NEAR(v, 2.0, 2e-3);
    for (const char* a : {"emission", "reflectance", "patch_id", "level", "area"})
        EXPECT_NE(findArray(mesh.cellData, a), nullptr) << a;

    // The image sees the inside of the cube: radiance B / pi.
    const Image img = readPfm(out / "image.pfm");
    ASSERT_EQ(img.width, 24);
    ASSERT_EQ(img.height, 16);
    EXPECT_NEAR(img.at(12, 8).x, 2.0 / kPi, 2e-3);
}

TEST_F(Cli, HierarchicalFurnaceWritesLinks) {
    const Result r = run("solve furnace --method hierarchical --out h -q --render none");
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_TRUE(fs::is_regular_file(dir / "h" / "links.vtp"));
    const PolyData mesh = readVtp(dir / "h" / "mesh.vtp");
    const DataArray* b = findArray(mesh.cellData, "radiosity");
    const DataArray* area = findArray(mesh.cellData, "area");
    ASSERT_NE(b, nullptr);
    ASSERT_NE(area, nullptr);
    // The CLI's part: the solution arrives intact (its accuracy element by
    // element is tested with the hierarchy); the area-weighted mean is E / (1 - rho).
    double sum = 0.0, weight = 0.0;
    for (std::size_t e = 0; e < mesh.cellCount(); ++e) {
        sum += area->values[e] * b->values[3 * e];
        weight += area->values[e];
    }
    EXPECT_NEAR(sum / weight, 2.0, 1e-2);

    // hierarchical-dm: the leaves in mesh.vtp, the display mesh with its
    // final gather in dm_mesh.vtp (in the furnace every point sees emitters
    // covering its whole hemisphere, so each vertex is E / (1 - rho) up to
    // the hierarchy's indirect part), and the segments.
    const auto d = run("solve furnace --method hierarchical-dm --out d -q --dm-mesh-size 0.2");
    ASSERT_EQ(d.rc, 0) << d.err;
    for (const char* f : {"mesh.vtp", "links.vtp", "dm_mesh.vtp", "discontinuities.vtp"})
        EXPECT_TRUE(fs::is_regular_file(dir / "d" / f)) << f;
    const PolyData dm = readVtp(dir / "d" / "dm_mesh.vtp");
    const DataArray* vb = findArray(dm.pointData, "radiosity");
    ASSERT_NE(vb, nullptr);
    ASSERT_GT(dm.points.size(), 8u);
    for (std::size_t v = 0; v < dm.points.size(); ++v) EXPECT_NEAR(vb->values[3 * v], 2.0, 2e-2);
    ASSERT_NE(findArray(dm.cellData, "patch_id"), nullptr);
}

TEST_F(Cli, HierarchicalOptionsReachTheSolver) {
    // The defaults shown by --help are the library's.
    const Result help = run("solve --help");
    ASSERT_EQ(help.rc, 0);
    EXPECT_NE(help.out.find("--linear-push BOOLEAN=true"), std::string::npos) << help.out;
    EXPECT_NE(help.out.find("--oracle-upper-bound BOOLEAN=false"), std::string::npos);
    EXPECT_NE(help.out.find("--max-initial-links UINT:POSITIVE=4000000"), std::string::npos);
    // The furnace has 6 faces, 15 facing pairs: a limit of 3 refuses it.
    Result r = run("solve furnace --max-initial-links 3 --out m -q --render none");
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find("--max-initial-links"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "m"));
    r = run("solve furnace --linear-push false --oracle-upper-bound true --out l -q --render none");
    ASSERT_EQ(r.rc, 0) << r.err;
    const auto stats = nlohmann::json::parse(readText(dir / "l" / "stats.json"));
    EXPECT_EQ(stats["parameters"]["linear_push"], false);
    EXPECT_EQ(stats["parameters"]["oracle_upper_bound"], true);
    EXPECT_EQ(stats["parameters"]["max_initial_links"], 4000000);
}

TEST_F(Cli, RerunReplacesOutput) {
    ASSERT_EQ(run("solve furnace --out o -q --resolution 8 --spp 1 --pfm").rc, 0);
    ASSERT_EQ(run("solve furnace --out o -q --resolution 12 --spp 1 --pfm").rc, 0);
    EXPECT_EQ(readPfm(dir / "o" / "image.pfm").width, 12);
    EXPECT_EQ(entries().size(), 1u);
    // --render none writes no image but keeps the old one of the same folder.
    ASSERT_EQ(run("solve furnace --out o -q --render none").rc, 0);
    EXPECT_TRUE(fs::exists(dir / "o" / "mesh.vtp"));
}

// A small open scene file whose [options] table sets defaults.
void writeSceneFiles(const fs::path& dir, const std::string& options) {
    std::ofstream(dir / "room.mtl") << "newmtl white\nKd 0.5 0.5 0.5\n"
                                       "newmtl light\nKd 0 0 0\nKe 1 1 1\n";
    std::ofstream(dir / "room.obj") << "mtllib room.mtl\n"
                                       "v 0 0 0\nv 0 0 1\nv 1 0 1\nv 1 0 0\n"
                                       "v 0 1 0\nv 1 1 0\nv 1 1 1\nv 0 1 1\n"
                                       "usemtl white\nf 1 2 3 4\n"
                                       "usemtl light\nf 5 6 7 8\n";
    std::ofstream(dir / "room.toml") << "[[mesh]]\nfile = \"room.obj\"\n[options]\n" << options;
}

TEST_F(Cli, SceneFileOptionsAreDefaultsTheCommandLineOverrides) {
    writeSceneFiles(dir, "method = \"progressive\"\nrender = \"none\"\nelements-per-patch = 4\n");
    Result r = run("solve room.toml --out a -q");
    ASSERT_EQ(r.rc, 0) << r.err;
    auto stats = nlohmann::json::parse(readText(dir / "a" / "stats.json"));
    EXPECT_EQ(stats["method"], "progressive");
    EXPECT_EQ(stats["options"]["method"]["source"], "scene file");
    EXPECT_EQ(stats["options"]["elements-per-patch"]["value"], 4);
    EXPECT_EQ(stats["elements"], 8);
    EXPECT_FALSE(fs::exists(dir / "a" / "image.png"));

    r = run("solve room.toml --out b -q --method uniform");
    ASSERT_EQ(r.rc, 0) << r.err;
    stats = nlohmann::json::parse(readText(dir / "b" / "stats.json"));
    EXPECT_EQ(stats["method"], "uniform");
    EXPECT_EQ(stats["options"]["method"]["source"], "command line");
}

TEST_F(Cli, SceneFileUnknownOrBadOptionIsAnInputError) {
    writeSceneFiles(dir, "no-such-option = 3\n");
    Result r = run("solve room.toml --out a -q");
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find("room.toml"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("no-such-option"), std::string::npos) << r.err;
    writeSceneFiles(dir, "spp = \"many\"\n");
    r = run("solve room.toml --out a -q");
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find("spp"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "a"));
}

TEST_F(Cli, ProgressiveSeries) {
    const Result r =
        run("solve cornell --method progressive --elements-per-patch 1 --pvd-every 10 --out p -q "
            "--render none");
    ASSERT_EQ(r.rc, 0) << r.err;
    const std::string pvd = readText(dir / "p" / "progressive.pvd");
    std::size_t steps = 0;
    for (const auto& e : fs::directory_iterator(dir / "p" / "steps")) {
        ++steps;
        EXPECT_NE(pvd.find("steps/" + e.path().filename().string()), std::string::npos);
    }
    EXPECT_GE(steps, 2u);
    EXPECT_NE(pvd.find("steps/step_0010.vtp"), std::string::npos);
    const PolyData first = readVtp(dir / "p" / "steps" / "step_0010.vtp");
    EXPECT_EQ(first.cellCount(), 20u);
}

TEST_F(Cli, Info) {
    Result r = run("info furnace");
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.out.find("patches    6"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("emitters"), std::string::npos);
    r = run("info cornell --json");
    ASSERT_EQ(r.rc, 0) << r.err;
    const auto j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["patches"], 20);
    EXPECT_EQ(j["emitters"], 1);
    EXPECT_EQ(j["materials"].size(), 4u);
    EXPECT_TRUE(entries().empty());
}

TEST_F(Cli, CompareFurnaceSolutionsAgree) {
    const Result r =
        run("compare furnace --reference uniform:4 --method uniform --elements-per-patch 16 "
            "--resolution 24x16 --cache-dir cache --out c -q");
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.out.find("relative L1"), std::string::npos) << r.out;
    const auto j = nlohmann::json::parse(readText(dir / "c" / "compare.json"));
    EXPECT_LT(j["differences"]["relative_l1"].get<double>(), 1e-3);
    EXPECT_LT(j["differences"]["relative_max"].get<double>(), 1e-3);
    EXPECT_EQ(j["reference"]["elements"], 24);
    EXPECT_EQ(j["method"]["elements"], 96);
    const std::string vtm = readText(dir / "c" / "compare.vtm");
    EXPECT_NE(vtm.find("reference.vtp"), std::string::npos);
    EXPECT_NE(vtm.find("method.vtp"), std::string::npos);
    for (const char* f : {"reference.vtp", "method.vtp"}) {
        const PolyData pd = readVtp(dir / "c" / f);
        const DataArray* d = findArray(pd.cellData, "difference");
        ASSERT_NE(d, nullptr) << f;
        EXPECT_EQ(d->values.size(), 3 * pd.cellCount());
    }
    // The two camera images agree as the meshes do, and their relative
    // difference is pictured with a colour bar below the 24 x 16 image.
    const auto& im = j["images"];
    EXPECT_EQ(im["width"], 24);
    EXPECT_EQ(im["height"], 16);
    EXPECT_LT(im["image_error"]["relative_rmse"].get<double>(), 1e-3);
    EXPECT_EQ(im["difference_image"]["file"], "compare_diff.png");
    EXPECT_EQ(readImage(dir / "c" / "method.exr").width, 24);
    EXPECT_EQ(readImage(dir / "c" / "reference.exr").height, 16);
    EXPECT_TRUE(fs::exists(dir / "c" / "compare_diff.png"));
}

TEST_F(Cli, CompareWorksWithTheDiscontinuityMethod) {
    // hierarchical-dm is compared through its display mesh, against a
    // uniform mesh and against the plain hierarchy; in the furnace all are
    // B = E / (1 - rho) = 2 up to their accuracy (1% for the hierarchies).
    for (const char* ref : {"uniform:4", "hierarchical"}) {
        const Result r = run(std::string("compare furnace --reference ") + ref +
                             " --method hierarchical-dm --dm-mesh-size 0.2 --cache-dir cache "
                             "--out c -q");
        ASSERT_EQ(r.rc, 0) << ref << ": " << r.err;
        const auto j = nlohmann::json::parse(readText(dir / "c" / "compare.json"));
        EXPECT_LT(j["differences"]["relative_l2"].get<double>(), 1e-2) << ref;
        EXPECT_GT(j["method"]["elements"].get<int>(), 12) << ref;  // display triangles
        for (const char* f : {"reference.vtp", "method.vtp"})
            EXPECT_NE(findArray(readVtp(dir / "c" / f).cellData, "difference"), nullptr) << f;
    }
}

TEST_F(Cli, ARunReplacesThePreviousRunsOutputsAsAWhole) {
    Result r = run("solve furnace --method hierarchical-dm --dm-mesh-size 0.2 --out o -q");
    ASSERT_EQ(r.rc, 0) << r.err;
    ASSERT_TRUE(fs::exists(dir / "o" / "dm_mesh.vtp"));
    ASSERT_TRUE(fs::exists(dir / "o" / "links.vtp"));
    std::ofstream(dir / "o" / "notes.txt") << "mine";
    r = run("solve furnace --method uniform --out o -q");
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_TRUE(fs::exists(dir / "o" / "mesh.vtp"));
    EXPECT_FALSE(fs::exists(dir / "o" / "dm_mesh.vtp"));
    EXPECT_FALSE(fs::exists(dir / "o" / "links.vtp"));
    EXPECT_FALSE(fs::exists(dir / "o" / "discontinuities.vtp"));
    EXPECT_TRUE(fs::exists(dir / "o" / "notes.txt"));
}

TEST_F(Cli, ImpossibleMeshBudgetsAreRefusedWithTheNumberNeeded) {
    Result r = run("solve cornell --method uniform --max-edge 1e-6 --out o -q");
    EXPECT_EQ(r.rc, 1) << r.err;
    EXPECT_NE(r.err.find("uniform mesh: max edge 1e-06 would need"), std::string::npos) << r.err;
    r = run("solve cornell --method uniform --elements-per-patch 2000000000 --out o -q");
    EXPECT_EQ(r.rc, 1) << r.err;
    EXPECT_NE(r.err.find("elements per patch would need"), std::string::npos) << r.err;
    r = run("solve cornell --method hierarchical-dm --dm-mesh-size 1e-6 --out o -q");
    EXPECT_EQ(r.rc, 1) << r.err;
    EXPECT_NE(r.err.find("display mesh: a refinement size of 1e-06"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "o"));
}

TEST_F(Cli, BinaryPointsFileAndHugePfmNameTheFile) {
    fs::create_symlink("/dev/zero", dir / "zero.csv");
    Result r = run("reference cornell --points zero.csv --out ref.csv -q");
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find("zero.csv: binary data"), std::string::npos) << r.err;
    std::ofstream(dir / "huge.pfm", std::ios::binary) << "PF\n1000000 1000000\n-1\n"
                                                      << std::string(12, '\0');
    std::ofstream(dir / "small.pfm", std::ios::binary) << "PF\n1 1\n-1\n" << std::string(12, '\0');
    r = run("image-error huge.pfm small.pfm");
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find("huge.pfm: the PFM header claims"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace hrad
