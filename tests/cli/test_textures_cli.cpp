// `hrad solve --display texture|auto --textures`: the texture-rendered image
// against the vertex-colour one, textured/ files, stats.json, bad values.
#include "cli_fixture.h"

#include <hrad/core/image.h>
#include <hrad/core/obj_loader.h>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>

namespace fs = std::filesystem;
using namespace hrad::testing;

namespace {

class Textures : public CliFixture {
  protected:
    // A quick solution of the Cornell box: 16 elements per patch, the same
    // every run (deterministic), shown by `display`.
    Result solve(const std::string& out, const std::string& extra) {
        return run(
            "solve cornell --method uniform --elements-per-patch 16 --resolution 96 -q "
            "--out " +
            out + " " + extra);
    }
    nlohmann::json stats(const std::string& out) const {
        return nlohmann::json::parse(readText(dir / out / "stats.json"));
    }
    // sqrt(sum (a - r)^2 / sum r^2) over pixels and channels.
    double relativeRmse(const std::string& a, const std::string& r) const {
        const hrad::Image x = hrad::readExr(dir / a / "image.exr");
        const hrad::Image y = hrad::readExr(dir / r / "image.exr");
        double num = 0.0, den = 0.0;
        for (std::size_t k = 0; k < x.pixels.size(); ++k)
            for (int c = 0; c < 3; ++c) {
                num += std::pow(x.pixels[k][c] - y.pixels[k][c], 2);
                den += std::pow(y.pixels[k][c], 2);
            }
        return std::sqrt(num / den);
    }
};

TEST_F(Textures, TextureImageMatchesTheVertexImageWithinTheTexelSize) {
    ASSERT_EQ(solve("v", "").rc, 0);
    const Result coarse = solve("t1", "--display texture --texel-size 0.02");
    ASSERT_EQ(coarse.rc, 0) << coarse.err;
    const Result fine = solve("t2", "--display texture --texel-size 0.005");
    ASSERT_EQ(fine.rc, 0) << fine.err;
    // The bicubic reconstruction differs from the interpolated vertex values
    // by a fraction of the field's change over a texel. Over the image that
    // stays below a tenth of the texel size (a fraction of the diameter):
    // radiosity changes by less than its own value across a wall, so a
    // texture shifted by half a texel would already miss the bound. And it
    // shrinks with the texel size.
    const double eCoarse = relativeRmse("t1", "v"), eFine = relativeRmse("t2", "v");
    RecordProperty("relative_rmse_texel_0.02", std::to_string(eCoarse));
    RecordProperty("relative_rmse_texel_0.005", std::to_string(eFine));
    EXPECT_LT(eCoarse, 0.1 * 0.02);
    EXPECT_LT(eFine, 0.1 * 0.005);
    EXPECT_LT(eFine, 0.5 * eCoarse);
    EXPECT_GT(eCoarse, 0.0);  // the texture was used
    const nlohmann::json s = stats("t2");
    EXPECT_EQ(s["image"]["display"], "texture");
    EXPECT_EQ(s["display"]["mode"], "texture");
    EXPECT_EQ(s["display"]["patches"]["texture"], s["scene"]["patches"]);
    EXPECT_EQ(s["display"]["triangles"], 38);  // the Cornell box's patches as triangles
    EXPECT_DOUBLE_EQ(s["display"]["cost"].get<double>(),
                     38.0 + 0.125 * s["display"]["texels"].get<double>());
    // The vertex display costs its mesh's triangles.
    const nlohmann::json sv = stats("v");
    EXPECT_EQ(sv["display"]["mode"], "vertex");
    EXPECT_GE(sv["display"]["triangles"].get<int>(), 16 * 20);
}

TEST_F(Textures, AutoMeetsTheToleranceBelowTheVertexCost) {
    ASSERT_EQ(solve("v", "").rc, 0);
    const Result r = solve("a", "--display auto --display-tolerance 0.05");
    ASSERT_EQ(r.rc, 0) << r.err;
    const nlohmann::json s = stats("a"), sv = stats("v");
    const nlohmann::json& d = s["display"];
    EXPECT_EQ(d["mode"], "auto");
    EXPECT_EQ(d["tolerance"], 0.05);
    EXPECT_LE(d["max_error"].get<double>(), 0.05);
    EXPECT_GT(d["patches"]["texture"].get<int>(), 0);
    EXPECT_EQ(d["patches"]["texture"].get<int>() + d["patches"]["vertex"].get<int>(),
              s["scene"]["patches"].get<int>());
    EXPECT_EQ(d["modes"].size(), s["scene"]["patches"].get<std::size_t>());
    EXPECT_LT(d["cost"].get<double>(), sv["display"]["cost"].get<double>());
    EXPECT_LT(relativeRmse("a", "v"), 0.05);
}

// The hierarchical method with a Galerkin basis: its Lagrange cells
// (mesh_ho.vtu's and coarser cuts of the element trees) are candidates too.
class GalerkinDisplay : public Textures {
  protected:
    Result solveBasis(const std::string& out, const std::string& extra) {
        return run("solve cornell --method hierarchical --bounds-epsilon 1e-3 --resolution 64 -q "
                   "--out " +
                   out + " " + extra);
    }
};

TEST_F(GalerkinDisplay, AutoPicksHigherOrderCellsWithinTheTolerance) {
    for (const char* t : {"1", "2"}) {
        // At this loose epsilon the basis's field and the vertex colours
        // differ by 2-3% on the ceiling, so the tolerance is 3%.
        const Result r =
            solveBasis(std::string("q") + t,
                       std::string("--basis quadratic --display auto --display-tolerance 0.03 "
                                   "--threads ") +
                           t);
        ASSERT_EQ(r.rc, 0) << r.err;
    }
    ASSERT_EQ(solveBasis("v", "--basis quadratic").rc, 0);
    const nlohmann::json s = stats("q1"), sv = stats("v");
    const nlohmann::json& d = s["display"];
    const nlohmann::json& dv = sv["display"];
    // The smooth patches (the light, the ceiling's and back wall's) are
    // cheapest as a few quadratic cells.
    EXPECT_GE(d["patches"]["higher_order"].get<int>(), 2);
    const double tol = d["tolerance"].get<double>();
    std::size_t chosen = 0;
    for (std::size_t p = 0; p < d["modes"].size(); ++p) {
        if (d["modes"][p] != "higher_order") continue;
        EXPECT_LE(d["errors"][p].get<double>(), tol) << "patch " << p;
        EXPECT_LT(d["costs"][p].get<double>(), dv["costs"][p].get<double>()) << "patch " << p;
        EXPECT_GE(d["higher_order_displays"][p].get<int>(), 0);
        ++chosen;
    }
    // At least one quadratic quad (9 nodes) each: the Cornell box's patches are quads.
    EXPECT_GE(d["nodes"].get<std::size_t>(), 9 * chosen);
    EXPECT_LT(d["cost"].get<double>(), dv["cost"].get<double>());
    // image.png shows the chosen fields: within the tolerance of the vertex
    // colours, but not them.
    const double e = relativeRmse("q1", "v");
    EXPECT_GT(e, 0.0);
    EXPECT_LT(e, tol);
    // The same for any thread count.
    EXPECT_EQ(s["display"], stats("q2")["display"]);
    EXPECT_EQ(readText(dir / "q1" / "image.exr"), readText(dir / "q2" / "image.exr"));
}

TEST_F(GalerkinDisplay, TheConstantBasisHasNoHigherOrderCells) {
    // Even where any error would do.
    const Result r = solveBasis("c", "--display auto --display-tolerance 10");
    ASSERT_EQ(r.rc, 0) << r.err;
    EXPECT_EQ(stats("c")["display"]["patches"]["higher_order"], 0);
    EXPECT_EQ(stats("c")["display"]["nodes"], 0);
    EXPECT_FALSE(fs::exists(dir / "c" / "mesh_ho.vtu"));
}

TEST_F(GalerkinDisplay, HigherOrderShowsEveryPatchFromTheBasisAtTheCutAsked) {
    for (const char* t : {"1", "2"}) {
        const Result r = solveBasis(std::string("h") + t,
                                    std::string("--basis quadratic --display higher-order "
                                                "--threads ") +
                                        t);
        ASSERT_EQ(r.rc, 0) << r.err;
    }
    const Result r0 = solveBasis("h0", "--basis quadratic --display higher-order "
                                       "--higher-order-depth 0");
    ASSERT_EQ(r0.rc, 0) << r0.err;
    ASSERT_EQ(solveBasis("v", "--basis quadratic").rc, 0);
    const nlohmann::json s = stats("h1"), s0 = stats("h0");
    const int patches = s["scene"]["patches"].get<int>();
    for (const nlohmann::json* j : {&s, &s0}) {
        const nlohmann::json& d = (*j)["display"];
        EXPECT_EQ(d["mode"], "higher-order");
        EXPECT_EQ(d["patches"]["higher_order"], patches);
        EXPECT_DOUBLE_EQ(d["cost"].get<double>(), d["triangles"].get<double>() +
                                                      0.125 * d["nodes"].get<double>());
    }
    EXPECT_EQ(s["display"]["higher_order_cut"], -1);
    EXPECT_EQ(s0["display"]["higher_order_cut"], 0);
    // Depth 0: one cell per patch root, a quad's 2 triangles and 9 nodes
    // (cost 2 + 9/8), a triangle's 1 and 6 (1 + 6/8), except on the floor:
    // its root holds the area hidden under the blocks, which no cell
    // averages into the lit floor, so its cells are the contact split's
    // pieces. The Cornell box's patches as triangles are 38 (as its
    // textured display's polygons).
    int single = 0, more = 0;
    for (const nlohmann::json& c : s0["display"]["costs"]) {
        const double cost = c.get<double>();
        if (cost == 2.0 + 9.0 / 8.0 || cost == 1.0 + 6.0 / 8.0)
            ++single;
        else if (cost > 2.0 + 9.0 / 8.0)
            ++more;
    }
    EXPECT_EQ(single, patches - 1);
    EXPECT_EQ(more, 1);
    EXPECT_GT(s0["display"]["triangles"].get<int>(), 38);
    // The leaves cost more than the coarsest cut, and (2 triangles and 9
    // nodes per quad leaf) more than their own vertex colours.
    EXPECT_GT(s["display"]["cost"].get<double>(), s0["display"]["cost"].get<double>());
    EXPECT_GT(s["display"]["cost"].get<double>(), stats("v")["display"]["cost"].get<double>());
    // Both show the same solution as the vertex colours: the leaves' field
    // within a few per cent of them (the basis against the vertex
    // reconstruction, each within the method's error of the radiosity), the
    // projection onto one cell per patch further off.
    const double e = relativeRmse("h1", "v"), e0 = relativeRmse("h0", "v");
    RecordProperty("relative_rmse_leaves", std::to_string(e));
    RecordProperty("relative_rmse_depth0", std::to_string(e0));
    EXPECT_GT(e, 0.0);
    EXPECT_LT(e, 0.05);
    EXPECT_GT(e0, e);
    // The same for any thread count.
    EXPECT_EQ(s["display"], stats("h2")["display"]);
    EXPECT_EQ(readText(dir / "h1" / "image.exr"), readText(dir / "h2" / "image.exr"));
    // The constant basis has no cells to show: one line naming the option.
    const Result c = solveBasis("c", "--display higher-order");
    EXPECT_EQ(c.rc, 1) << c.err;
    EXPECT_NE(c.err.find("--display higher-order"), std::string::npos) << c.err;
    EXPECT_EQ(std::count(c.err.begin(), c.err.end(), '\n'), 1) << c.err;
    EXPECT_FALSE(fs::exists(dir / "c"));
}

TEST_F(GalerkinDisplay, TexturesOfTheBasisHoldItsPolynomial) {
    // The leaves' quadratic field drawn per pixel, and bicubic textures of
    // it (--texture-source basis) and of the vertex values (the default).
    ASSERT_EQ(solveBasis("h", "--basis quadratic --display higher-order").rc, 0);
    const std::string tex = "--basis quadratic --display texture --texel-size 0.002 ";
    const Result rb = solveBasis("tb", tex + "--texture-source basis --textures");
    ASSERT_EQ(rb.rc, 0) << rb.err;
    ASSERT_EQ(solveBasis("tr", tex).rc, 0);
    // Bicubic reconstruction reproduces a quadratic, so a texture of the
    // basis is its field except within two texels of an element's edge,
    // where the field jumps; a texture of the vertex values differs from it
    // everywhere by the reconstructions' difference (a few per cent).
    const double eBasis = relativeRmse("tb", "h"), eRender = relativeRmse("tr", "h");
    RecordProperty("relative_rmse_basis_texture", std::to_string(eBasis));
    RecordProperty("relative_rmse_vertex_texture", std::to_string(eRender));
    EXPECT_GT(eRender, 0.0);
    EXPECT_LT(eBasis, 0.05 * eRender);
    const nlohmann::json s = stats("tb");
    EXPECT_EQ(s["display"]["texture_source"], "basis");
    EXPECT_EQ(s["textures"]["source"], "basis");
    EXPECT_EQ(stats("tr")["display"]["texture_source"], "render");
    // Without a basis field, or with nothing textured: one line naming it.
    for (const char* args : {"--display texture --texture-source basis",
                             "--basis quadratic --texture-source basis"}) {
        const Result r = solveBasis("x", args);
        EXPECT_EQ(r.rc, 1) << args << "\n" << r.err;
        EXPECT_NE(r.err.find("--texture-source"), std::string::npos) << args << "\n" << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << "\n" << r.err;
        EXPECT_FALSE(fs::exists(dir / "x")) << args;
    }
}

TEST_F(GalerkinDisplay, ABasisOnlyTheHierarchiesUseIsNamedWhereItHasNoEffect) {
    // A polynomial display asked of a method without one is refused; a
    // basis given to such a method is said to do nothing.
    for (const char* method : {"uniform", "progressive", "adaptive"}) {
        const Result r = run(std::string("solve cornell --method ") + method +
                             " --display higher-order --out x -q");
        EXPECT_EQ(r.rc, 1) << method << "\n" << r.err;
        EXPECT_NE(r.err.find("--display higher-order needs a non-constant --basis"),
                  std::string::npos)
            << r.err;
        EXPECT_FALSE(fs::exists(dir / "x"));
    }
    const Result dm = run("solve cornell --basis linear --display higher-order "
                          "--higher-order-depth 0 --out x -q");
    EXPECT_EQ(dm.rc, 1) << dm.err;
    EXPECT_NE(dm.err.find("hierarchical-dm shows its leaves only"), std::string::npos) << dm.err;
    EXPECT_FALSE(fs::exists(dir / "x"));
    const Result w = run("solve cornell --method uniform --elements-per-patch 4 --basis linear "
                         "--render none --out w");
    ASSERT_EQ(w.rc, 0) << w.err;
    EXPECT_NE(w.err.find("--basis linear has no effect with --method uniform"), std::string::npos)
        << w.err;
}

TEST_F(Textures, TexturedFilesAreWrittenAndReload) {
    const Result r = solve("o", "--textures --texture-page 256 --texel-size 0.005");
    ASSERT_EQ(r.rc, 0) << r.err;
    const nlohmann::json s = stats("o");
    const int pages = s["textures"]["pages"].get<int>();
    ASSERT_GT(pages, 1);  // 256 texels wide: the Cornell box needs more than one page
    for (const char* f : {"scene.obj", "scene.mtl", "scene.gltf", "scene.bin"})
        EXPECT_TRUE(fs::is_regular_file(dir / "o" / "textured" / f)) << f;
    for (int k = 0; k < pages; ++k) {
        for (const char* ext : {"png", "exr"})
            EXPECT_TRUE(fs::is_regular_file(dir / "o" / "textured" /
                                            ("page_" + std::to_string(k) + "." + ext)));
        const hrad::Image page =
            hrad::readExr(dir / "o" / "textured" / ("page_" + std::to_string(k) + ".exr"));
        EXPECT_EQ(page.width, 256);
        EXPECT_EQ(page.height, s["textures"]["page_heights"][std::size_t(k)].get<int>());
    }
    // hrad reads the OBJ back as the scene it came from.
    hrad::Scene back;
    hrad::loadObj(dir / "o" / "textured" / "scene.obj", back);
    EXPECT_EQ(back.patches.size(), s["scene"]["patches"].get<std::size_t>());
    const nlohmann::json& power = s["scene"]["emitted_power"];
    for (int c = 0; c < 3; ++c)
        EXPECT_NEAR(back.emittedPower()[c], power[std::size_t(c)].get<double>(),
                    1e-9 * power[std::size_t(c)].get<double>());
    // Without --textures there is no textured/ folder; a second run removes it.
    ASSERT_EQ(solve("o", "").rc, 0);
    EXPECT_FALSE(fs::exists(dir / "o" / "textured"));
    EXPECT_FALSE(stats("o").contains("textures"));
}

TEST_F(Textures, SameResultForAnyThreadCount) {
    for (const char* t : {"1", "2"}) {
        const Result r =
            solve(std::string("t") + t, std::string("--display auto --textures --threads ") + t);
        ASSERT_EQ(r.rc, 0) << r.err;
    }
    EXPECT_EQ(stats("t1")["display"], stats("t2")["display"]);
    for (const char* f : {"image.exr", "textured/page_0.exr", "textured/page_0.png",
                          "textured/scene.obj", "textured/scene.gltf", "textured/scene.bin"})
        EXPECT_EQ(readText(dir / "t1" / f), readText(dir / "t2" / f)) << f;
}

TEST_F(Textures, BadValuesNameTheOption) {
    const std::vector<std::pair<std::string, std::string>> usage = {
        {"--display texels", "--display"},
        {"--texel-size 0", "--texel-size"},
        {"--texel-size 2", "--texel-size"},
        {"--texel-size nan", "--texel-size"},
        {"--texture-gutter 0", "--texture-gutter"},
        {"--texture-page 8", "--texture-page"},
        {"--display-tolerance -1", "--display-tolerance"},
        {"--texel-cost inf", "--texel-cost"},
        {"--higher-order-depth -2", "--higher-order-depth"},
        {"--higher-order-depth x", "--higher-order-depth"},
    };
    for (const auto& [args, name] : usage) {
        const Result r = run("solve furnace --out x " + args);
        EXPECT_EQ(r.rc, 2) << args << "\n" << r.err;
        EXPECT_NE(r.err.find(name), std::string::npos) << args << "\n" << r.err;
        EXPECT_FALSE(fs::exists(dir / "x")) << args;
    }
    // Values each in range that do not fit together: exit code 1, one line.
    Result r = run("solve furnace --out x --display texture --render none");
    EXPECT_EQ(r.rc, 1) << r.err;
    EXPECT_NE(r.err.find("--display texture needs a rendered image"), std::string::npos) << r.err;
    // A cut depth without the display it sets would be silently ignored.
    r = run("solve furnace --out x --higher-order-depth 1 --render none -q");
    EXPECT_EQ(r.rc, 1) << r.err;
    EXPECT_NE(r.err.find("--higher-order-depth sets the cut shown by --display higher-order"),
              std::string::npos)
        << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(dir / "x"));
    r =
        run("solve cornell --method uniform --elements-per-patch 1 --out x --textures "
            "--texel-size 0.0005 --texture-page 64 --render none -q");
    EXPECT_EQ(r.rc, 1) << r.err;
    EXPECT_NE(r.err.find("--texture-page"), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(fs::exists(dir / "x"));
}

}  // namespace
