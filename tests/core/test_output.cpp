// Atomic output folders, image files, timers, and rendering a known scene.
#include <hrad/core/error.h>
#include <hrad/core/image.h>
#include <hrad/core/output_dir.h>
#include <hrad/core/peak_memory.h>
#include <hrad/core/phase_timer.h>
#include <hrad/core/render.h>

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fstream>
#include <sstream>
#include <thread>

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wsign-compare"
#define STB_IMAGE_IMPLEMENTATION
#include <stb/stb_image.h>
#pragma GCC diagnostic pop

namespace hrad {
namespace {

namespace fs = std::filesystem;

struct TempDir {
    fs::path path;
    explicit TempDir(const std::string& tag) {
        path = fs::temp_directory_path() /
               ("hrad-test-output-" + tag + "-" + std::to_string(getpid()));
        fs::remove_all(path);
        fs::create_directories(path);
    }
    ~TempDir() { fs::remove_all(path); }
    std::size_t entries() const {
        return std::size_t(std::distance(fs::directory_iterator(path), fs::directory_iterator()));
    }
};

std::string readText(const fs::path& p) {
    std::ifstream f(p);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
}

void writeRaw(const fs::path& p, const std::string& text) {
    std::ofstream(p) << text;
}

TEST(OutputDir, LeavesNothingWhenNotCommitted) {
    TempDir tmp("uncommitted");
    const fs::path target = tmp.path / "run";
    {
        OutputDir out(target);
        writeRaw(out.file("a.txt"), "a");
        writeRaw(out.file("steps/b.txt"), "b");
        EXPECT_FALSE(fs::exists(target));
    }
    EXPECT_FALSE(fs::exists(target));
    EXPECT_EQ(tmp.entries(), 0u);  // the staging folder is gone too
}

TEST(OutputDir, NothingCreatedUnderMissingParents) {
    TempDir tmp("parents");
    const fs::path target = tmp.path / "x" / "y" / "run";
    {
        OutputDir out(target);
        writeRaw(out.file("a.txt"), "a");
    }
    EXPECT_EQ(tmp.entries(), 0u);
    {
        OutputDir out(target);
        writeRaw(out.file("a.txt"), "a");
        out.commit();
    }
    EXPECT_EQ(readText(target / "a.txt"), "a");
    EXPECT_EQ(std::distance(fs::directory_iterator(tmp.path), fs::directory_iterator()), 1);
}

TEST(OutputDir, CommitReplacesFilesOfTheSameName) {
    TempDir tmp("replace");
    const fs::path target = tmp.path / "run";
    fs::create_directories(target);
    writeRaw(target / "a.txt", "old");
    writeRaw(target / "keep.txt", "keep");
    {
        OutputDir out(target);
        writeRaw(out.file("a.txt"), "new");
        writeRaw(out.file("steps/s.txt"), "s");
        out.file("announced-but-not-written.txt");
        // Before commit the old file is intact.
        EXPECT_EQ(readText(target / "a.txt"), "old");
        out.commit();
    }
    EXPECT_EQ(readText(target / "a.txt"), "new");
    EXPECT_EQ(readText(target / "keep.txt"), "keep");
    EXPECT_EQ(readText(target / "steps" / "s.txt"), "s");
    EXPECT_FALSE(fs::exists(target / "announced-but-not-written.txt"));
    EXPECT_EQ(tmp.entries(), 1u);  // only `run`, no staging folder
}

TEST(OutputDir, CommitRemovesThePreviousRunsOtherOutputs) {
    TempDir tmp("stale");
    const fs::path target = tmp.path / "run";
    {
        OutputDir out(target);
        writeRaw(out.file("dm_mesh.vtp"), "dm");
        writeRaw(out.file("links.vtp"), "links");
        writeRaw(out.file("steps/pass_1.vtp"), "p");
        writeRaw(out.file("stats.json"), "1");
        out.commit();
    }
    writeRaw(target / "notes.txt", "mine");
    {
        OutputDir out(target);
        writeRaw(out.file("mesh.vtp"), "mesh");
        writeRaw(out.file("stats.json"), "2");
        out.commit();
    }
    EXPECT_EQ(readText(target / "stats.json"), "2");
    EXPECT_EQ(readText(target / "mesh.vtp"), "mesh");
    EXPECT_FALSE(fs::exists(target / "dm_mesh.vtp"));
    EXPECT_FALSE(fs::exists(target / "links.vtp"));
    EXPECT_FALSE(fs::exists(target / "steps"));
    EXPECT_EQ(readText(target / "notes.txt"), "mine");  // not an output of hrad
}

TEST(OutputDir, StagingFoldersOfDeadProcessesAreRemoved) {
    TempDir tmp("dead");
    // The pid of a process that has exited (and been reaped).
    const pid_t child = fork();
    if (child == 0) _exit(0);
    ASSERT_GT(child, 0);
    int status = 0;
    waitpid(child, &status, 0);
    const fs::path dead = tmp.path / (".run.tmp-" + std::to_string(child));
    const fs::path alive = tmp.path / (".run.tmp-1");  // init never dies
    fs::create_directories(dead / "sub");
    fs::create_directories(alive);
    writeRaw(dead / "sub" / "x.vtp", "x");
    {
        OutputDir out(tmp.path / "run");
        writeRaw(out.file("a.txt"), "a");
        out.commit();
    }
    EXPECT_FALSE(fs::exists(dead));
    EXPECT_TRUE(fs::exists(alive));
}

TEST(OutputDir, RejectsEscapingNames) {
    TempDir tmp("escape");
    OutputDir out(tmp.path / "run");
    EXPECT_THROW(out.file("../evil.txt"), Error);
    EXPECT_THROW(out.file("/etc/evil.txt"), Error);
}

TEST(WriteTextFile, ReplacesAtomically) {
    TempDir tmp("text");
    writeTextFile(tmp.path / "f.json", "{}");
    writeTextFile(tmp.path / "f.json", "{\"a\": 1}");
    EXPECT_EQ(readText(tmp.path / "f.json"), "{\"a\": 1}");
    EXPECT_EQ(tmp.entries(), 1u);
    EXPECT_THROW(writeTextFile(tmp.path / "no" / "such" / "f.json", "x"), Error);
}

Image testImage() {
    Image img(5, 3);
    for (int y = 0; y < 3; ++y)
        for (int x = 0; x < 5; ++x) img.at(x, y) = Color(x + 0.25, y * 1e3, -1.5 + x * y);
    return img;
}

TEST(Images, PfmRoundTrip) {
    TempDir tmp("pfm");
    const Image img = testImage();
    writePfm(tmp.path / "i.pfm", img);
    const Image back = readPfm(tmp.path / "i.pfm");
    ASSERT_EQ(back.width, 5);
    ASSERT_EQ(back.height, 3);
    for (std::size_t i = 0; i < img.pixels.size(); ++i)
        for (int c = 0; c < 3; ++c)
            EXPECT_FLOAT_EQ(float(back.pixels[i][c]), float(img.pixels[i][c]));
    EXPECT_EQ(readText(tmp.path / "i.pfm").substr(0, 3), "PF\n");
}

TEST(Images, PfmWithAHugeClaimedSizeNamesTheFile) {
    TempDir tmp("pfmhuge");
    const fs::path p = tmp.path / "huge.pfm";
    writeRaw(p, "PF\n2000000000 2000000000\n-1\n" + std::string(48, '\0'));
    try {
        readPfm(p);
        FAIL() << "accepted";
    } catch (const Error& e) {
        const std::string msg = e.what();
        EXPECT_NE(msg.find("huge.pfm: the PFM header claims 2000000000 x 2000000000"),
                  std::string::npos)
            << msg;
    }
    // One pixel short of its header.
    const Image img = testImage();
    writePfm(tmp.path / "i.pfm", img);
    std::string text = readText(tmp.path / "i.pfm");
    writeRaw(p, text.substr(0, text.size() - 12));
    EXPECT_THROW(readPfm(p), Error);
}

TEST(Images, PngIsWrittenAndToneMapped) {
    TempDir tmp("png");
    Image img(4, 2);
    img.at(0, 0) = Color(1.0);    // reference white
    img.at(1, 0) = Color(0.25);   // darker
    img.at(2, 0) = Color(100.0);  // saturates
    writePng(tmp.path / "fixed.png", img, ToneMapping{ToneMap::Clamp, 1.0});
    int w = 0, h = 0, n = 0;
    unsigned char* px = stbi_load((tmp.path / "fixed.png").string().c_str(), &w, &h, &n, 3);
    ASSERT_NE(px, nullptr);
    EXPECT_EQ(w, 4);
    EXPECT_EQ(h, 2);
    EXPECT_EQ(px[0], 255);       // 1.0 -> 255
    EXPECT_NEAR(px[3], 137, 1);  // sRGB(0.25) = 0.537
    EXPECT_EQ(px[6], 255);       // clamped
    EXPECT_EQ(px[3 * 4], 0);     // black stays black
    stbi_image_free(px);

    // The 99th percentile of the 8 pixels is the saturating one: 100 -> 0.9.
    EXPECT_NEAR(automaticExposure(img), 0.009, 1e-15);
}

TEST(ToneMap, OperatorsMapRadianceIntoTheUnitRange) {
    const ToneMapping clamp{ToneMap::Clamp, 2.0};
    EXPECT_EQ(clamp.apply(Color(0.25)), Color(0.5));
    EXPECT_EQ(clamp.apply(Color(3.0)), Color(1.0));
    EXPECT_EQ(clamp.apply(Color(-1.0, std::nan(""), 0.0)), Color(0.0));
    // Reinhard et al. 2002: L / (1 + L) on luminance, so grey 1 maps to 1/2
    // and the hue of a colour is kept.
    const ToneMapping reinhard{ToneMap::Reinhard, 1.0};
    EXPECT_NEAR(reinhard.apply(Color(1.0)).x, 0.5, 1e-12);
    const Color c = reinhard.apply(Color(0.4, 0.2, 0.1));
    EXPECT_NEAR(c.x / c.y, 2.0, 1e-12);
    EXPECT_NEAR(c.y / c.z, 2.0, 1e-12);
    // Narkowicz's ACES fit: 0 -> 0, increasing, at 1 from about 10 on.
    const ToneMapping aces{ToneMap::Aces, 1.0};
    EXPECT_EQ(aces.apply(Color(0.0)), Color(0.0));
    double last = 0.0;
    for (double x = 0.01; x < 100.0; x *= 1.5) {
        const double v = aces.apply(Color(x)).x;
        if (x < 2.0)
            EXPECT_GT(v, last);
        else
            EXPECT_GE(v, last);
        EXPECT_LE(v, 1.0);
        last = v;
    }
    EXPECT_EQ(last, 1.0);
    for (ToneMap op : {ToneMap::Clamp, ToneMap::Reinhard, ToneMap::Aces})
        EXPECT_EQ(parseToneMap(toneMapName(op)), op);
    EXPECT_FALSE(parseToneMap("filmic").has_value());
}

TEST(Images, ExrHeaderKeepsAttributes) {
    TempDir tmp("exrattr");
    writeExr(tmp.path / "a.exr", testImage(), {{"hrad:pngExposure", "1.5"}});
    const std::string bytes = readText(tmp.path / "a.exr");
    EXPECT_NE(bytes.find("hrad:pngExposure"), std::string::npos);
    EXPECT_NE(bytes.find("1.5"), std::string::npos);
}

TEST(Images, ExrIsWritten) {
    TempDir tmp("exr");
    writeExr(tmp.path / "i.exr", testImage());
    const std::string bytes = readText(tmp.path / "i.exr");
    ASSERT_GE(bytes.size(), 4u);
    // OpenEXR magic number 20000630.
    EXPECT_EQ(static_cast<unsigned char>(bytes[0]), 0x76);
    EXPECT_EQ(static_cast<unsigned char>(bytes[1]), 0x2f);
    EXPECT_EQ(static_cast<unsigned char>(bytes[2]), 0x31);
    EXPECT_EQ(static_cast<unsigned char>(bytes[3]), 0x01);
}

TEST(PhaseTimer, AccumulatesPhases) {
    PhaseTimer t;
    t.start("load");
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    t.start("solve");  // stops "load"
    t.stop();
    t.start("load");
    t.stop();
    EXPECT_GE(t.seconds("load"), 0.004);
    EXPECT_GE(t.seconds("solve"), 0.0);
    EXPECT_EQ(t.seconds("absent"), 0.0);
    const auto j = t.toJson();
    EXPECT_TRUE(j.contains("load"));
    EXPECT_TRUE(j.contains("solve"));
    EXPECT_NEAR(j["total"].get<double>(), t.seconds("load") + t.seconds("solve"), 1e-12);
}

TEST(PeakMemory, IsPositive) {
    EXPECT_GT(peakMemoryBytes(), std::size_t(1) << 20);
}

// A camera facing a single emitting quad: every pixel that sees the quad
// shows its radiance Le = B / pi, every other pixel is black.
struct QuadScene {
    Scene scene;
    Color le{1.5, 0.5, 0.25};
    QuadScene() {
        scene.materials.push_back(Material{"light", Color(0.0), le, false});
        scene.addPatch({{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}}, 0);  // normal +z
    }
};

TEST(Render, PixelsOnEmittingQuadEqualLe) {
    QuadScene q;
    Visibility vis(q.scene);
    Camera cam;
    cam.position = {0, 0, 4};
    cam.target = {0, 0, 0};
    cam.up = {0, 1, 0};
    cam.verticalFovDeg = 40.0;
    cam.width = 48;
    cam.height = 32;
    const ShadeFn shade = [&](int p, Vec3) { return q.scene.exitance(p) * kInvPi; };
    const Image img = renderImage(vis, cam, shade, 1);
    ASSERT_EQ(img.width, 48);
    ASSERT_EQ(img.height, 32);
    // The quad spans atan(1/4) = 14 deg of the 20 deg half field of view.
    const double tanHalf = std::tan(20.0 * kPi / 180.0);
    int lit = 0;
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) {
            const double sx = (2.0 * (x + 0.5) / img.width - 1.0) * tanHalf * 1.5;
            const double sy = (1.0 - 2.0 * (y + 0.5) / img.height) * tanHalf;
            const bool onQuad = std::abs(sx * 4) < 1 && std::abs(sy * 4) < 1;
            const bool nearEdge =
                std::abs(std::abs(sx * 4) - 1) < 0.05 || std::abs(std::abs(sy * 4) - 1) < 0.05;
            if (nearEdge) continue;
            const Color c = img.at(x, y);
            if (onQuad) {
                ++lit;
                EXPECT_NEAR(c.x, q.le.x, 1e-12);
                EXPECT_NEAR(c.y, q.le.y, 1e-12);
                EXPECT_NEAR(c.z, q.le.z, 1e-12);
            } else {
                EXPECT_EQ(c, Color(0.0));
            }
        }
    EXPECT_GT(lit, 100);
    // Stratified supersampling keeps the interior exact and is deterministic.
    const Image a = renderImage(vis, cam, shade, 4), b = renderImage(vis, cam, shade, 4);
    EXPECT_NEAR(a.at(24, 16).x, q.le.x, 1e-12);
    EXPECT_EQ(a.pixels, b.pixels);
}

// A saturating emitter (radiance 20 at exposure 1): with 4 samples a pixel
// on its edge is white or black in the display image, never between;
// adaptive edge sampling averages the tone-mapped samples of 64 rays, so
// the edge shows intermediate greys, and the pixel's radiance stays the
// mean of its samples.
TEST(Render, EdgesOfASaturatingEmitterAreAntiAliased) {
    QuadScene q;
    q.scene.materials[0].emission = Color(20.0);  // radiance Ke
    Visibility vis(q.scene);
    Camera cam;
    cam.position = {0.3, 0.2, 4};
    cam.target = {0.3, 0.2, 0};
    cam.up = {0.2, 1, 0};  // edges not aligned with the pixel grid
    cam.verticalFovDeg = 40.0;
    cam.width = cam.height = 40;
    const ShadeFn shade = [&](int p, Vec3) { return q.scene.exitance(p) * kInvPi; };
    auto greys = [](const Image& display) {
        int n = 0;
        for (const Color& c : display.pixels) n += c.x > 0.05 && c.x < 0.95;
        return n;
    };
    RenderSettings s;
    s.spp = 4;
    s.edgeSpp = 4;
    const Rendering plain = render(vis, cam, shade, s);
    s.edgeSpp = 64;
    const Rendering aa = render(vis, cam, shade, s), again = render(vis, cam, shade, s);
    EXPECT_EQ(plain.edgePixels, 0u);
    EXPECT_GT(aa.edgePixels, 40u);
    EXPECT_LT(aa.edgePixels, 200u);
    // Tone-mapping the mean radiance saturates every partly covered pixel
    // (a quarter of 20 is still 5): the notched edge of a plain renderer.
    Image meanThenToneMap(plain.radiance.width, plain.radiance.height);
    for (std::size_t i = 0; i < meanThenToneMap.pixels.size(); ++i)
        meanThenToneMap.pixels[i] = s.toneMapping.apply(plain.radiance.pixels[i]);
    EXPECT_EQ(greys(meanThenToneMap), 0);
    EXPECT_GT(greys(aa.display), 40);
    // A 4-sample pixel has a display value of 0, 1/4, 1/2, 3/4 or 1 only.
    for (const Color& c : plain.display.pixels)
        EXPECT_NEAR(c.x * 4.0, std::round(c.x * 4.0), 1e-12);
    EXPECT_EQ(aa.radiance.pixels, again.radiance.pixels);
    EXPECT_EQ(aa.display.pixels, again.display.pixels);
    for (const Color& c : aa.radiance.pixels) EXPECT_LE(c.x, 20.0 + 1e-12);
}

TEST(Render, BackFacesOfOneSidedPatchesAreSkipped) {
    QuadScene q;
    Visibility vis(q.scene);
    Camera cam;
    cam.position = {0, 0, -4};
    cam.target = {0, 0, 0};
    cam.width = cam.height = 8;
    const Image img =
        renderImage(vis, cam, [&](int p, Vec3) { return q.scene.exitance(p) * kInvPi; });
    for (const Color& c : img.pixels) EXPECT_EQ(c, Color(0.0));
}

}  // namespace
}  // namespace hrad
