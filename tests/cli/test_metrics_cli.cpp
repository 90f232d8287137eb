// References, error metrics and image error end to end: the cache of meshed
// references, errors near shadow boundaries, `hrad image-error` and
// `hrad solve --reference-image`.
#include <hrad/core/image.h>

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>
#include <nlohmann/json.hpp>
#include "cli_fixture.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wsign-compare"
#define STB_IMAGE_IMPLEMENTATION
#include <stb/stb_image.h>
#pragma GCC diagnostic pop

namespace hrad {
namespace {

namespace fs = std::filesystem;

using hrad::testing::readText;

using hrad::testing::readCsvRows;

int columnOf(const std::vector<std::string>& header, const std::string& name) {
    for (std::size_t i = 0; i < header.size(); ++i)
        if (header[i] == name) return int(i);
    ADD_FAILURE() << "no column " << name;
    return 0;
}

/// A floor 10 x 10 at z = 0, a unit cube standing on it at [2,3]^2, a 2 x 2
/// light facing down at z = 5 over the floor's centre.
void writeBlockScene(const fs::path& dir, const std::string& name, double floorReflectance) {
    std::ofstream(dir / (name + ".mtl")) << "newmtl floor\nKd " << floorReflectance << " "
                                         << floorReflectance << " " << floorReflectance
                                         << "\nnewmtl block\nKd 0.5 0.5 0.5\n"
                                            "newmtl light\nKd 0 0 0\nKe 5 5 5\n";
    std::ofstream(dir / (name + ".obj"))
        << "mtllib " << name << ".mtl\n"
        << "v 0 0 0\nv 10 0 0\nv 10 10 0\nv 0 10 0\n"  // 1-4 floor
           "v 2 2 0\nv 3 2 0\nv 3 3 0\nv 2 3 0\n"      // 5-8 block base
           "v 2 2 1\nv 3 2 1\nv 3 3 1\nv 2 3 1\n"      // 9-12 block top
           "v 4 4 5\nv 6 4 5\nv 6 6 5\nv 4 6 5\n"      // 13-16 light
           "usemtl floor\nf 1 2 3 4\n"
           "usemtl block\nf 9 10 11 12\nf 5 6 10 9\nf 6 7 11 10\nf 7 8 12 11\nf 8 5 9 12\n"
           "usemtl light\nf 13 16 15 14\n";
}

class MetricsCli : public hrad::testing::CliFixture {
  protected:
    std::vector<fs::path> cacheFiles(const std::string& ext = ".vtp") const {
        std::vector<fs::path> f;
        if (!fs::exists(dir / "cache")) return f;
        for (const auto& e : fs::directory_iterator(dir / "cache"))
            if (e.path().extension() == ext) f.push_back(e.path());
        return f;
    }
};

TEST_F(MetricsCli, MeshedReferenceIsCachedByContentAndParameters) {
    ASSERT_EQ(run("sample-points furnace --per-patch 2 --out pts.csv").rc, 0);
    Result r =
        run("reference furnace --points pts.csv --out a.csv --method uniform:4 "
            "--cache-dir cache");
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.out.find("solved"), std::string::npos) << r.out;
    ASSERT_EQ(cacheFiles().size(), 1u);
    const fs::path entry = cacheFiles()[0];
    const auto mtime = fs::last_write_time(entry);

    // The same parameters, spelt differently: loaded, the file untouched,
    // identical numbers.
    r =
        run("reference furnace --points pts.csv --out b.csv --method "
            "uniform:elements-per-patch=4 --cache-dir cache");
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.out.find("loaded from the cache"), std::string::npos) << r.out;
    EXPECT_EQ(readText(dir / "a.csv"), readText(dir / "b.csv"));
    EXPECT_EQ(fs::last_write_time(entry), mtime);
    EXPECT_EQ(cacheFiles().size(), 1u);

    // The furnace answer B = E / (1 - rho) = 2, se = 0, cell and vertex columns.
    const auto rows = readCsvRows(dir / "a.csv");
    ASSERT_EQ(rows.size(), 13u);
    const int b = columnOf(rows[0], "B_r"), se = columnOf(rows[0], "se_r"),
              cell = columnOf(rows[0], "cell_g"), vertex = columnOf(rows[0], "vertex_b");
    for (std::size_t i = 1; i < rows.size(); ++i) {
        EXPECT_NEAR(std::stod(rows[i][b]), 2.0, 2e-3);
        EXPECT_EQ(std::stod(rows[i][se]), 0.0);
        EXPECT_NEAR(std::stod(rows[i][cell]), 2.0, 2e-3);
        EXPECT_NEAR(std::stod(rows[i][vertex]), 2.0, 2e-3);
    }

    // Any changed parameter misses.
    r =
        run("reference furnace --points pts.csv --out c.csv --method "
            "uniform:4,shadow-rays=4 --cache-dir cache");
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.out.find("solved"), std::string::npos) << r.out;
    EXPECT_EQ(cacheFiles().size(), 2u);
    r =
        run("reference furnace --points pts.csv --out c.csv --method uniform:4,solve-bounds "
            "--cache-dir cache");  // a flag is a parameter too
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.out.find("solved"), std::string::npos) << r.out;
    EXPECT_EQ(cacheFiles().size(), 3u);
    r =
        run("reference furnace --points pts.csv --out c.csv --method uniform:4 --no-cache "
            "--cache-dir cache");
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.out.find("solved"), std::string::npos) << r.out;
    EXPECT_EQ(cacheFiles().size(), 3u);
    EXPECT_EQ(cacheFiles(".json").size(), 3u);  // a readable note beside each entry

    // A damaged entry is solved again and replaced, with a warning.
    fs::resize_file(entry, fs::file_size(entry) / 2);
    r = run("reference furnace --points pts.csv --out e.csv --method uniform:4 --cache-dir cache");
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.out.find("solved"), std::string::npos) << r.out;
    EXPECT_NE(r.err.find("truncated or damaged"), std::string::npos) << r.err;
    EXPECT_EQ(readText(dir / "a.csv"), readText(dir / "e.csv"));
    r = run("reference furnace --points pts.csv --out e.csv --method uniform:4 --cache-dir cache");
    EXPECT_NE(r.out.find("loaded from the cache"), std::string::npos) << r.out;

    // A bad specification names the option.
    r = run("reference furnace --points pts.csv --out d.csv --method uniform:no-such=1");
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find("--method uniform:no-such=1"), std::string::npos) << r.err;
}

TEST_F(MetricsCli, CacheKeyFollowsSceneContentNotFileName) {
    writeBlockScene(dir, "a", 0.5);
    writeBlockScene(dir, "b", 0.5);  // the same content under another name
    writeBlockScene(dir, "c", 0.6);  // one reflectance changed
    ASSERT_EQ(run("sample-points a.obj --per-patch 1 --out pts.csv").rc, 0);
    const std::string ref = " --points pts.csv --method uniform:4 --cache-dir cache --out ";
    Result r = run("reference a.obj" + ref + "a.csv");
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.out.find("solved"), std::string::npos) << r.out;
    r = run("reference b.obj" + ref + "b.csv");
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.out.find("loaded from the cache"), std::string::npos) << r.out;
    EXPECT_EQ(readText(dir / "a.csv"), readText(dir / "b.csv"));
    r = run("reference c.obj" + ref + "c.csv");
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.out.find("solved"), std::string::npos) << r.out;
    EXPECT_EQ(cacheFiles().size(), 2u);
}

TEST_F(MetricsCli, SolveAndCompareUseTheCache) {
    const std::string solve =
        "solve furnace --method uniform --elements-per-patch 9 --render none -q "
        "--reference uniform:4 --cache-dir cache --out ";
    ASSERT_EQ(run(solve + "s1").rc, 0);
    ASSERT_EQ(run(solve + "s2").rc, 0);
    const auto j1 = nlohmann::json::parse(readText(dir / "s1" / "stats.json"));
    const auto j2 = nlohmann::json::parse(readText(dir / "s2" / "stats.json"));
    const auto& e1 = j1["reference_error"];
    EXPECT_EQ(e1["method_reference"]["from_cache"], false);
    EXPECT_EQ(j2["reference_error"]["method_reference"]["from_cache"], true);
    EXPECT_EQ(e1["method_reference"]["key"], j2["reference_error"]["method_reference"]["key"]);
    EXPECT_EQ(e1["cell"], j2["reference_error"]["cell"]);
    EXPECT_EQ(e1["cell"]["points"], 6 * 16);  // the default: 16 points per patch
    // Both are close to the exact furnace: their difference is small.
    EXPECT_LT(e1["vertex"]["luminance"]["l2"].get<double>(), 2e-3);

    const std::string compare =
        "compare furnace --reference uniform:4 --method uniform --elements-per-patch 9 -q "
        "--cache-dir cache --out ";
    ASSERT_EQ(run(compare + "c1").rc, 0);
    const Result r = run(compare + "c2");
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.out.find("reference loaded from the cache"), std::string::npos) << r.out;
    const auto c1 = nlohmann::json::parse(readText(dir / "c1" / "compare.json"));
    const auto c2 = nlohmann::json::parse(readText(dir / "c2" / "compare.json"));
    EXPECT_EQ(c1["reference"]["cache"]["from_cache"], true);  // solve stored it already
    EXPECT_EQ(c1["differences"], c2["differences"]);
    EXPECT_EQ(cacheFiles().size(), 1u);
}

TEST_F(MetricsCli, ErrorsNearShadowBoundaries) {
    writeBlockScene(dir, "block", 0.5);
    // Scene diameter 15: the default distance 0.01 is 0.15. Point A lies 0.01
    // from the block's lit side (the contact segment x = 3 on the floor); B and
    // C are lit and far from every shadow (the light is at x, y >= 4, the
    // block's shadow falls towards x, y < 2).
    std::ofstream(dir / "ref.csv") << "x,y,z,nx,ny,nz,B_r,B_g,B_b\n"
                                      "3.01,2.5,0,0,0,1,1,1,1\n"
                                      "3.5,2.5,0,0,0,1,1,1,1\n"
                                      "9.5,9.5,0,0,0,1,1,1,1\n";
    const Result r =
        run("solve block.obj --method uniform --elements-per-patch 4 --render none -q "
            "--reference ref.csv --out s");
    ASSERT_EQ(r.rc, 0) << r.err;
    const auto rows = readCsvRows(dir / "s" / "points.csv");
    ASSERT_EQ(rows.size(), 4u);
    const int d = columnOf(rows[0], "boundary_distance"), near = columnOf(rows[0], "near_boundary");
    EXPECT_NEAR(std::stod(rows[1][d]), 0.01, 1e-6);
    EXPECT_EQ(rows[1][near], "1");
    EXPECT_GT(std::stod(rows[2][d]), 0.15);
    EXPECT_EQ(rows[2][near], "0");
    EXPECT_EQ(rows[3][near], "0");

    const auto j = nlohmann::json::parse(readText(dir / "s" / "stats.json"))["reference_error"];
    EXPECT_EQ(j["near_boundaries"]["points"], 1);
    EXPECT_NEAR(j["near_boundaries"]["distance"].get<double>(), 0.15, 1e-12);
    // At least the four contacts of the block's sides on the floor.
    EXPECT_GE(j["near_boundaries"]["segments_by_order"][0].get<int>(), 4);
    EXPECT_GT(j["near_boundaries"]["segments"].get<int>(),
              j["near_boundaries"]["segments_by_order"][0].get<int>());  // and shadow edges
    EXPECT_EQ(j["cell_near_boundaries"]["points"], 1);
    EXPECT_EQ(j["vertex_near_boundaries"]["points"], 1);
    EXPECT_EQ(j["cell"]["points"], 3);
    // The near-boundary norm is the norm of point A alone.
    const auto pa = rows[1];
    const double cellA = std::stod(pa[columnOf(rows[0], "cell_g")]);
    EXPECT_NEAR(j["cell_near_boundaries"]["g"]["l1"].get<double>(), std::abs(cellA - 1.0), 1e-6);

    // A larger distance takes in the second point; 0 turns the subset off.
    ASSERT_EQ(run("solve block.obj --method uniform --elements-per-patch 4 --render none -q "
                  "--reference ref.csv --boundary-distance 0.04 --out s2")
                  .rc,
              0);
    EXPECT_EQ(nlohmann::json::parse(readText(
                  dir / "s2" / "stats.json"))["reference_error"]["near_boundaries"]["points"],
              2);
    ASSERT_EQ(run("solve block.obj --method uniform --elements-per-patch 4 --render none -q "
                  "--reference ref.csv --boundary-distance 0 --out s3")
                  .rc,
              0);
    EXPECT_FALSE(
        nlohmann::json::parse(readText(dir / "s3" / "stats.json"))["reference_error"].contains(
            "cell_near_boundaries"));
}

TEST_F(MetricsCli, ImageErrorOfKnownImages) {
    Image ref(2, 2), img(2, 2);
    for (Color& c : ref.pixels) c = Color(2.0);
    img = ref;
    img.at(0, 1) = Color(3.0);
    writeExr(dir / "ref.exr", ref);
    writePfm(dir / "img.pfm", img);
    Result r = run("image-error img.pfm ref.exr --out e.json");
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_NE(r.out.find("relative RMSE 0.25"), std::string::npos) << r.out;
    const auto j = nlohmann::json::parse(readText(dir / "e.json"));
    EXPECT_NEAR(j["relative_rmse"].get<double>(), 0.25, 1e-12);
    EXPECT_NEAR(j["rmse"].get<double>(), 0.5, 1e-12);
    // The false-colour difference beside the JSON: the 2x2 image above a
    // colour bar, the changed pixel (+50%) red and the others the map's
    // neutral grey.
    ASSERT_TRUE(fs::exists(dir / "e_diff.png"));
    EXPECT_EQ(j["difference_image"]["range"].get<double>(), 0.5);
    int w = 0, h = 0, n = 0;
    unsigned char* px = stbi_load((dir / "e_diff.png").string().c_str(), &w, &h, &n, 3);
    ASSERT_NE(px, nullptr);
    EXPECT_EQ(w, 2);
    EXPECT_GT(h, 2);
    const unsigned char* changed = px + 3 * (1 * w + 0);
    EXPECT_GT(changed[0], 150);  // red
    EXPECT_LT(changed[2], 60);
    EXPECT_EQ(px[0], px[1]);  // unchanged: grey
    EXPECT_EQ(px[1], px[2]);
    stbi_image_free(px);
    writePfm(dir / "small.pfm", Image(1, 2));
    r = run("image-error small.pfm ref.exr");
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find("1 x 2"), std::string::npos) << r.err;
}

TEST_F(MetricsCli, SolveReportsImageError) {
    const std::string solve =
        "solve furnace --method uniform --elements-per-patch 4 --render flat -q ";
    ASSERT_EQ(run(solve + "--resolution 16 --out a").rc, 0);
    // The same rendering against itself (stored in half precision, relative
    // rounding below 2^-11), and against itself doubled: relative RMSE 1/2.
    Image twice = readImage(dir / "a" / "image.exr");
    for (Color& c : twice.pixels) c *= 2.0;
    writeExr(dir / "twice.exr", twice);
    ASSERT_EQ(run(solve + "--resolution 16 --reference-image a/image.exr --out b").rc, 0);
    ASSERT_EQ(run(solve + "--resolution 16 --reference-image twice.exr --out c").rc, 0);
    const auto b = nlohmann::json::parse(readText(dir / "b" / "stats.json"))["image_error"];
    const auto c = nlohmann::json::parse(readText(dir / "c" / "stats.json"))["image_error"];
    EXPECT_LT(b["relative_rmse"].get<double>(), 1.0 / 2048);
    EXPECT_NEAR(c["relative_rmse"].get<double>(), 0.5, 1.0 / 2048);
    EXPECT_EQ(c["width"], 16);
    EXPECT_TRUE(fs::exists(dir / "c" / "image_diff.png"));
    // The display transform is recorded: fixed exposure 1, clamp, by default.
    const auto im = nlohmann::json::parse(readText(dir / "a" / "stats.json"))["image"];
    EXPECT_EQ(im["exposure"].get<double>(), 1.0);
    EXPECT_EQ(im["exposure_automatic"], false);
    EXPECT_EQ(im["tone_map"], "clamp");
    EXPECT_EQ(im["spp"], 4);
    const std::string exr = readText(dir / "a" / "image.exr");
    EXPECT_NE(exr.find("hrad:pngToneMap"), std::string::npos);
    ASSERT_EQ(run(solve + "--resolution 16 --tone-map aces --exposure 0 --out e").rc, 0);
    const auto ie = nlohmann::json::parse(readText(dir / "e" / "stats.json"))["image"];
    EXPECT_EQ(ie["tone_map"], "aces");
    EXPECT_EQ(ie["exposure_automatic"], true);
    EXPECT_GT(ie["exposure"].get<double>(), 0.0);
    // A reference of another size stops before solving, naming the fix.
    const Result r = run(solve + "--resolution 8 --reference-image a/image.exr --out d");
    EXPECT_EQ(r.rc, 1);
    EXPECT_NE(r.err.find("--resolution 16x16"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "d"));
}

}  // namespace
}  // namespace hrad
