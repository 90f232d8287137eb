// Radiosity textures: layout, packing, sampling and bicubic reconstruction.
#include <hrad/core/builtin_scenes.h>
#include <hrad/core/error.h>
#include <hrad/core/radiosity_texture.h>
#include <hrad/core/sampling.h>

#include <gtest/gtest.h>

namespace hrad {
namespace {

// Linear in the world position, a different plane per channel; defined on
// the whole plane, so the gutters hold its extrapolation.
Color linearField(Vec3 p) {
    return Color(1.0 + 2e-3 * p.x + 3e-3 * p.y, 1.5 - 1e-3 * p.x + 0.25e-3 * p.z,
                 4.0 + 0.1e-3 * p.x - 2e-3 * p.y + 1e-3 * p.z);
}

PatchFieldFn linearPatchField(const Scene& scene) {
    return [&scene](int patch, Vec2 uv) {
        return linearField(scene.patches[std::size_t(patch)].frame.toWorld(uv));
    };
}

// A point uniformly inside a convex patch (fan of triangles from vertex 0,
// chosen by area).
Vec2 pointInPatch(const Patch& p, Rng& rng) {
    std::vector<double> areas;
    double total = 0.0;
    for (std::size_t k = 1; k + 1 < p.local.size(); ++k) {
        areas.push_back(0.5 *
                        std::abs(cross2(p.local[k] - p.local[0], p.local[k + 1] - p.local[0])));
        total += areas.back();
    }
    double pick = rng.uniform() * total;
    std::size_t k = 0;
    while (k + 1 < areas.size() && pick > areas[k]) pick -= areas[k++];
    double a = rng.uniform(), b = rng.uniform();
    if (a + b > 1.0) {
        a = 1.0 - a;
        b = 1.0 - b;
    }
    return p.local[0] + a * (p.local[k + 1] - p.local[0]) + b * (p.local[k + 2] - p.local[0]);
}

double maxRelDiff(Color a, Color b) {
    const Color d = glm::abs(a - b) / glm::max(glm::abs(b), Color(1e-300));
    return std::max({d.x, d.y, d.z});
}

TEST(RadiosityTexture, SamplingIsExactAtTexelCentres) {
    const Scene scene = builtinScene("cornell");
    const TextureAtlas atlas = bakeTextureAtlas(scene, linearPatchField(scene), {0.01, 2, 1024});
    for (const TextureChart& c : atlas.charts)
        for (int j = 0; j < c.ny; ++j)
            for (int i = 0; i < c.nx; ++i) {
                const Vec2 uv = c.texelCentre(i, j);
                const Color want =
                    linearField(scene.patches[std::size_t(c.patch)].frame.toWorld(uv));
                // Pages store what they are given (double): exact up to rounding.
                ASSERT_LT(maxRelDiff(atlas.nearest(c.patch, uv), want), 1e-12) << c.patch;
                ASSERT_LT(maxRelDiff(atlas.bilinear(c.patch, uv), want), 1e-12) << c.patch;
                ASSERT_LT(maxRelDiff(atlas.bicubic(c.patch, uv), want), 1e-12) << c.patch;
            }
}

TEST(RadiosityTexture, BicubicReproducesALinearFieldEverywhereInside) {
    const Scene scene = builtinScene("cornell");
    const TextureAtlas atlas = bakeTextureAtlas(scene, linearPatchField(scene), {0.01, 1, 1024});
    Rng rng(7);
    for (std::size_t p = 0; p < scene.patches.size(); ++p) {
        const Patch& patch = scene.patches[p];
        for (int s = 0; s < 200; ++s) {
            const Vec2 uv = s < int(patch.local.size()) ? patch.local[std::size_t(s)]
                                                        : pointInPatch(patch, rng);
            const Color want = linearField(patch.frame.toWorld(uv));
            ASSERT_LT(maxRelDiff(atlas.bicubic(int(p), uv), want), 1e-12) << p << " " << s;
            ASSERT_LT(maxRelDiff(atlas.bilinear(int(p), uv), want), 1e-12) << p << " " << s;
        }
    }
}

TEST(RadiosityTexture, BicubicReproducesAQuadraticButBilinearDoesNot) {
    Scene scene;
    scene.materials.push_back(Material{"white", Color(0.5), Color(0.0), false});
    scene.addPatch({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, 0);
    const auto quad = [](Vec2 q) { return 1.0 + q.x * q.x - 2.0 * q.x * q.y + 0.5 * q.y * q.y; };
    const TextureAtlas atlas = bakeTextureAtlas(
        scene, [&](int, Vec2 uv) { return Color(quad(uv)); }, {0.1 / std::sqrt(2.0), 1, 64});
    Rng rng(3);
    double bilinearErr = 0.0;
    for (int s = 0; s < 500; ++s) {
        const Vec2 uv(rng.uniform(), rng.uniform());
        EXPECT_NEAR(atlas.bicubic(0, uv).x, quad(uv), 1e-12);
        bilinearErr = std::max(bilinearErr, std::abs(atlas.bilinear(0, uv).x - quad(uv)));
    }
    EXPECT_GT(bilinearErr, 1e-4);
}

TEST(RadiosityTexture, PackingHasNoOverlapAndKeepsTheGutter) {
    const Scene scene = builtinScene("cornell");
    // Small pages, so charts spread over several pages and shelves.
    const TextureAtlasOptions o{0.006, 3, 256};
    const TextureAtlas atlas = bakeTextureAtlas(scene, linearPatchField(scene), o);
    ASSERT_EQ(atlas.charts.size(), scene.patches.size());
    EXPECT_GT(atlas.pages.size(), 1u);
    std::vector<std::vector<int>> owner;
    for (const Image& page : atlas.pages) {
        EXPECT_EQ(page.width, o.pageSize);
        EXPECT_LE(page.height, o.pageSize);
        owner.emplace_back(std::size_t(page.width) * page.height, -1);
    }
    const double texel = o.texelSize * scene.diameter();
    for (const TextureChart& c : atlas.charts) {
        EXPECT_EQ(c.gutter, o.gutter);
        EXPECT_LE(c.spacing.x, texel * (1 + 1e-9));
        EXPECT_LE(c.spacing.y, texel * (1 + 1e-9));
        ASSERT_GE(c.x0, 0);
        ASSERT_GE(c.y0, 0);
        const Image& page = atlas.pages[std::size_t(c.page)];
        ASSERT_LE(c.x0 + c.width(), page.width);
        ASSERT_LE(c.y0 + c.height(), page.height);
        // The chart's rectangle, gutter included, belongs to it alone.
        for (int y = c.y0; y < c.y0 + c.height(); ++y)
            for (int x = c.x0; x < c.x0 + c.width(); ++x) {
                int& o2 = owner[std::size_t(c.page)][std::size_t(y) * page.width + x];
                ASSERT_EQ(o2, -1) << "charts " << o2 << " and " << c.patch << " overlap";
                o2 = c.patch;
            }
        // Every point of the patch maps inside the border texels, so a
        // filter reaching `gutter` texels beyond never leaves the chart.
        const Patch& patch = scene.patches[std::size_t(c.patch)];
        for (const Vec2& q : patch.local) {
            const Vec2 px = c.pixelCoord(q);
            EXPECT_GE(px.x, c.x0 + c.gutter + 0.5 - 1e-9);
            EXPECT_LE(px.x, c.x0 + c.width() - c.gutter - 0.5 + 1e-9);
            EXPECT_GE(px.y, c.y0 + c.gutter + 0.5 - 1e-9);
            EXPECT_LE(px.y, c.y0 + c.height() - c.gutter - 0.5 + 1e-9);
        }
    }
    EXPECT_EQ(atlas.texels(), [&] {
        std::size_t n = 0;
        for (const auto& page : owner)
            for (int id : page) n += id >= 0;
        return n;
    }());
}

TEST(RadiosityTexture, ClosestPointInConvexPolygon) {
    const std::vector<Vec2> square{{0, 0}, {1, 0}, {1, 1}, {0, 1}};
    EXPECT_EQ(closestPointInConvex2d(square, Vec2(0.3, 0.6)), Vec2(0.3, 0.6));
    EXPECT_EQ(closestPointInConvex2d(square, Vec2(2.0, 0.5)), Vec2(1.0, 0.5));
    EXPECT_EQ(closestPointInConvex2d(square, Vec2(-1.0, -3.0)), Vec2(0.0, 0.0));
}

TEST(RadiosityTexture, BadOptionsNameTheOption) {
    const Scene scene = builtinScene("cornell");
    const PatchFieldFn field = linearPatchField(scene);
    auto message = [&](TextureAtlasOptions o) {
        try {
            bakeTextureAtlas(scene, field, o);
        } catch (const Error& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    EXPECT_NE(message({0.0, 2, 1024}).find("--texel-size"), std::string::npos);
    EXPECT_NE(message({-1.0, 2, 1024}).find("--texel-size"), std::string::npos);
    EXPECT_NE(message({std::nan(""), 2, 1024}).find("--texel-size"), std::string::npos);
    EXPECT_NE(message({0.01, 0, 1024}).find("--texture-gutter"), std::string::npos);
    EXPECT_NE(message({0.01, 2, 8}).find("--texture-page"), std::string::npos);
    // A chart larger than a page names the patch and both options.
    const std::string big = message({0.0005, 2, 256});
    EXPECT_NE(big.find("patch"), std::string::npos) << big;
    EXPECT_NE(big.find("--texture-page"), std::string::npos) << big;
}

}  // namespace
}  // namespace hrad
