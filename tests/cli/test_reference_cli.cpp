// `hrad sample-points` and `hrad reference` end to end on the furnace, whose
// radiosity is known exactly: B = E / (1 - rho) = 2.
#include <gtest/gtest.h>

#include "cli_fixture.h"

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
