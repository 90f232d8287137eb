// `hrad sample-points` and `hrad reference` end to end on the furnace, whose
// radiosity is known exactly: B = E / (1 - rho) = 2.
#include <gtest/gtest.h>

#include "cli_fixture.h"

#include <hrad/core/image.h>

#include <nlohmann/json.hpp>

#include <cmath>

#include <unistd.h>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;

using hrad::testing::readCsvRows;

TEST(ReferenceCli, FurnacePointsAreExactWithinTheirErrors) {
    const fs::path dir = fs::temp_directory_path() / ("hrad-ref-" + std::to_string(::getpid()));
    fs::create_directories(dir);
    const std::string pts = (dir / "pts.csv").string(), out = (dir / "ref.csv").string();
    const std::string cli = HRAD_CLI;
    ASSERT_EQ(
        std::system(
            (cli + " sample-points furnace --per-patch 2 --out " + pts + " > /dev/null").c_str()),
        0);
    ASSERT_EQ(std::system((cli + " reference furnace --points " + pts + " --out " + out +
                           " --min-paths 2048 --quiet > /dev/null")
                              .c_str()),
              0);
    const auto rows = readCsvRows(out);
    ASSERT_EQ(rows.size(), 1u + 12u);
    const auto& h = rows[0];
    ASSERT_EQ(h.size(), 7u + 6u);
    EXPECT_EQ(h[6], "patch_id");  // extra input columns are carried through
    EXPECT_EQ(h[7], "B_r");
    EXPECT_EQ(h[10], "se_r");
    for (std::size_t r = 1; r < rows.size(); ++r) {
        const double b = std::stod(rows[r][7]), se = std::stod(rows[r][10]);
        EXPECT_NEAR(b, 2.0, 5 * se + 1e-9);
        EXPECT_LT(se, 0.05);
    }
    // A point on no surface is an input error naming the points file and line.
    std::ofstream(dir / "off.csv") << "x,y,z,nx,ny,nz\n0.5,0.5,0.5,0,0,1\n";
    const int rc =
        std::system((cli + " reference furnace --points " + (dir / "off.csv").string() + " --out " +
                     (dir / "o.csv").string() + " 2> " + (dir / "err.txt").string())
                        .c_str());
    EXPECT_NE(rc, 0);
    std::ifstream err(dir / "err.txt");
    const std::string msg((std::istreambuf_iterator<char>(err)), {});
    EXPECT_NE(msg.find("off.csv:2"), std::string::npos) << msg;
    EXPECT_FALSE(fs::exists(dir / "o.csv"));
    fs::remove_all(dir);
}

TEST(ReferenceCli, SolveReportsErrorsAgainstAReference) {
    // A hand-written reference for the furnace: B = 2 at every sampled point.
    const fs::path dir = fs::temp_directory_path() / ("hrad-sref-" + std::to_string(::getpid()));
    fs::create_directories(dir);
    const std::string cli = HRAD_CLI;
    const std::string pts = (dir / "pts.csv").string();
    ASSERT_EQ(
        std::system(
            (cli + " sample-points furnace --per-patch 4 --out " + pts + " > /dev/null").c_str()),
        0);
    auto rows = readCsvRows(pts);
    {
        std::ofstream ref(dir / "ref.csv");
        ref << "x,y,z,nx,ny,nz,B_r,B_g,B_b\n";
        for (std::size_t r = 1; r < rows.size(); ++r)
            ref << rows[r][0] << ',' << rows[r][1] << ',' << rows[r][2] << ',' << rows[r][3] << ','
                << rows[r][4] << ',' << rows[r][5] << ",2,2,2\n";
    }
    const fs::path out = dir / "solve";
    ASSERT_EQ(
        std::system((cli + " solve furnace --method uniform --render none --quiet --reference " +
                     (dir / "ref.csv").string() + " --out " + out.string() + " > /dev/null")
                        .c_str()),
        0);
    std::ifstream in(out / "stats.json");
    const std::string stats((std::istreambuf_iterator<char>(in)), {});
    EXPECT_NE(stats.find("reference_error"), std::string::npos);
    EXPECT_NE(stats.find("vertex_non_emitting"), std::string::npos);
    // points.csv: one row per reference point; the solution is exact here, so
    // every cell value is 2 to the solver's tolerance.
    const auto p = readCsvRows(out / "points.csv");
    ASSERT_EQ(p.size(), rows.size());
    EXPECT_EQ(p[0][7], "cell_r");
    for (std::size_t r = 1; r < p.size(); ++r) EXPECT_NEAR(std::stod(p[r][7]), 2.0, 1e-4);
    fs::remove_all(dir);
}

// `hrad reference --image`: path-traced radiance at the pixel centres of the
// scene's camera, the very points `hrad solve --spp 1` shades. In the
// furnace every surface has B = 2, so every pixel on a surface is 2 / pi
// within its standard error, and the solution's own image (exact here)
// covers the same pixels and matches it.
class ReferenceImage : public hrad::testing::CliFixture {};

TEST_F(ReferenceImage, FurnacePixelsAreExactWithinTheirErrors) {
    const Result r = run("reference furnace --image 24x16 --min-paths 1024 -q --out ref.pfm");
    ASSERT_EQ(r.rc, 0) << r.err;
    const hrad::Image ref = hrad::readPfm(dir / "ref.pfm");
    ASSERT_EQ(ref.width, 24);
    ASSERT_EQ(ref.height, 16);
    const auto rows = readCsvRows(dir / "ref.csv");
    ASSERT_GT(rows.size(), 1u);
    ASSERT_EQ(rows[0].size(), 15u);
    EXPECT_EQ(rows[0][0], "px");
    EXPECT_EQ(rows[0][8], "patch_id");
    EXPECT_EQ(rows[0][9], "B_r");
    EXPECT_EQ(rows[0][12], "se_r");
    for (std::size_t k = 1; k < rows.size(); ++k) {
        const int x = std::stoi(rows[k][0]), y = std::stoi(rows[k][1]);
        const double b = std::stod(rows[k][9]), se = std::stod(rows[k][12]);
        EXPECT_NEAR(b, 2.0, 5 * se + 1e-9) << "pixel " << x << ", " << y;
        EXPECT_LT(se, 0.05);
        EXPECT_NEAR(ref.at(x, y).x, b / M_PI, 1e-6 * b);
        EXPECT_GE(std::stoi(rows[k][8]), 0);
    }
    const Result s = run("solve furnace --method uniform --resolution 24x16 --spp 1 --edge-spp 1 "
                         "--pfm -q --reference-image ref.pfm --out s");
    ASSERT_EQ(s.rc, 0) << s.err;
    const hrad::Image img = hrad::readPfm(dir / "s" / "image.pfm");
    std::size_t covered = 0;
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) {
            const bool hit = img.at(x, y).x > 0.0;
            covered += hit;
            EXPECT_EQ(hit, ref.at(x, y).x > 0.0) << "pixel " << x << ", " << y;
        }
    EXPECT_EQ(covered, rows.size() - 1);
    const std::string stats = hrad::testing::readText(dir / "s" / "stats.json");
    const auto j = nlohmann::json::parse(stats);
    EXPECT_LT(j["image_error"]["relative_rmse"].get<double>(), 0.02);
}

TEST_F(ReferenceImage, BadCombinationsNameTheOption) {
    Result r = run("reference furnace --out ref.pfm");
    EXPECT_EQ(r.rc, 1) << r.err;
    EXPECT_NE(r.err.find("--points or --image"), std::string::npos) << r.err;
    r = run("reference furnace --image 8 --points p.csv --out ref.pfm");
    EXPECT_EQ(r.rc, 1) << r.err;
    EXPECT_NE(r.err.find("--image: not with --points"), std::string::npos) << r.err;
    r = run("reference furnace --image 8 --out ref.csv");
    EXPECT_EQ(r.rc, 1) << r.err;
    EXPECT_NE(r.err.find("--out ref.csv"), std::string::npos) << r.err;
    r = run("reference furnace --image 8 --method uniform --out ref.pfm");
    EXPECT_EQ(r.rc, 1) << r.err;
    EXPECT_NE(r.err.find("--image: path tracing only"), std::string::npos) << r.err;
    r = run("reference furnace --image 0x3 --out ref.pfm");
    EXPECT_EQ(r.rc, 2) << r.err;
    EXPECT_NE(r.err.find("--image"), std::string::npos) << r.err;
    for (const char* f : {"ref.pfm", "ref.csv"}) EXPECT_FALSE(fs::exists(dir / f)) << f;
}
