// Every malformed input in tests/data/bad stops the loader with an InputError
// that names the file, the line where there is one, and the problem.
#include <hrad/core/error.h>
#include <hrad/core/obj_loader.h>
#include <hrad/core/scene_file.h>

#include <gtest/gtest.h>

#include "../bad_input.h"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>

using namespace hrad;
namespace fs = std::filesystem;

namespace {

using hrad::testing::expectedMessage;

std::vector<fs::path> corpus() {
    std::vector<fs::path> files;
    for (const auto& e : fs::directory_iterator(std::string(HRAD_TEST_DATA) + "/bad")) {
        const auto ext = e.path().extension();
        if ((ext == ".obj" || ext == ".toml") && e.path().filename() != "ok_scene.obj")
            files.push_back(e.path());
    }
    std::sort(files.begin(), files.end());
    return files;
}

}  // namespace

TEST(BadInput, CorpusIsLargeEnough) {
    EXPECT_GE(corpus().size(), 30u);
}

TEST(BadInput, EveryFileFailsWithItsMessage) {
    for (const fs::path& p : corpus()) {
        const std::string want = expectedMessage(p);
        ASSERT_FALSE(want.empty()) << p << " has no '# expect:' line";
        try {
            loadSceneSource(p.string());
            ADD_FAILURE() << p << " was accepted";
        } catch (const InputError& e) {
            const std::string msg = e.what();
            EXPECT_NE(msg.find(want), std::string::npos) << p << ": " << msg;
            // The message names a file of the corpus.
            EXPECT_NE(msg.find("bad/"), std::string::npos) << msg;
        } catch (const std::exception& e) {
            ADD_FAILURE() << p << " threw a non-input error: " << e.what();
        }
    }
}

TEST(BadInput, LineNumbersPointAtTheFace) {
    try {
        loadSceneSource(std::string(HRAD_TEST_DATA) + "/bad/obj_index_out_of_range.obj");
        FAIL();
    } catch (const InputError& e) {
        EXPECT_EQ(e.line(), 8);
        EXPECT_NE(std::string(e.what()).find("obj_index_out_of_range.obj:8:"), std::string::npos);
    }
}

TEST(BadInput, MissingFileAndUnknownScene) {
    EXPECT_THROW(loadSceneSource("/nonexistent/scene.obj"), InputError);
    EXPECT_THROW(loadSceneSource("no-such-builtin"), InputError);
}

TEST(BadInput, MillionDegenerateFacesStopAtTheFirst) {
    std::string text = "v 0 0 0\nv 1 0 0\nv 2 0 0\n";
    text.reserve(text.size() + 1000000 * 8);
    for (int i = 0; i < 1000000; ++i) text += "f 1 2 3\n";
    Scene s;
    parseMtl("newmtl w\nKd 0.5 0.5 0.5\n", "m.mtl", s);
    try {
        parseObj(text, "million.obj", {}, s);
        FAIL();
    } catch (const InputError& e) {
        EXPECT_EQ(e.line(), 4);
    }
}

namespace {

/// A fresh folder under the system temporary folder, removed at the end.
struct TempDir {
    fs::path path;
    explicit TempDir(const std::string& name)
        : path(fs::temp_directory_path() / fmt::format("hrad-{}-{}", name, ::getpid())) {
        fs::remove_all(path);
        fs::create_directories(path);
    }
    ~TempDir() { fs::remove_all(path); }
    fs::path write(const std::string& name, const std::string& text) const {
        const fs::path p = path / name;
        fs::create_directories(p.parent_path());
        std::ofstream(p, std::ios::binary) << text;
        return p;
    }
};

std::string loadError(const std::string& path) {
    try {
        loadSceneSource(path);
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

const char* kMtl = "newmtl light\nKd 0.5 0.5 0.5\nKe 1 1 1\n";

}  // namespace

TEST(BadInput, ByteOrderMarksAndLineContinuations) {
    TempDir d("bom");
    d.write("m.mtl", std::string("\xEF\xBB\xBF") + "newmtl light\nKd 0.5 \\\n 0.5 0.5\nKe 1 1 1\n");
    // The triangle lies back to back with the square (one facing the same
    // way would overlap it, and loading would cut it out of the square).
    d.write("s.obj", std::string("\xEF\xBB\xBF") +
                         "mtllib m.mtl\nusemtl light\nv 0 0 0\nv 1 0 0\r\nv 1 1 0\nv 0 1 0\n"
                         "f 1 2 \\\r\n 3 4\nf 4 \\\n\\\n 3 1\n");
    const SceneSource src = loadSceneSource((d.path / "s.obj").string());
    ASSERT_EQ(src.scene.patches.size(), 2u);
    EXPECT_EQ(src.scene.patches[0].vertices.size(), 4u);
    EXPECT_EQ(src.scene.materials[0].reflectance, Color(0.5));
    // A continued face reports the line where it starts.
    d.write("bad.obj", "mtllib m.mtl\nusemtl light\nv 0 0 0\nf 1 \\\n 2 9\n");
    EXPECT_NE(loadError((d.path / "bad.obj").string()).find("bad.obj:4:"), std::string::npos);
}

TEST(BadInput, HugePolygonsAreRefusedBeforeAnyWork) {
    std::string text = "v 0 0 0\n";
    const std::size_t n = kMaxPolygonVertices + 1;
    for (std::size_t i = 0; i < n; ++i) text += fmt::format("v {} {} 0\n", std::cos(i * 1e-3), i);
    text += "f";
    for (std::size_t i = 0; i < 20 * n; ++i) text += fmt::format(" {}", 1 + i % 3);
    text += "\n";
    Scene s;
    parseMtl(kMtl, "m.mtl", s);
    try {
        parseObj("usemtl light\n" + text, "huge.obj", {}, s);
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("at most 4096 per polygon"), std::string::npos)
            << e.what();
    }
    // The largest polygon allowed is loaded as one convex patch.
    std::string ok = "usemtl light\n";
    for (std::size_t i = 0; i < kMaxPolygonVertices; ++i) {
        const double a = 2 * kPi * double(i) / double(kMaxPolygonVertices);
        ok += fmt::format("v {} {} 0\n", std::cos(a), std::sin(a));
    }
    ok += "f";
    for (std::size_t i = 0; i < kMaxPolygonVertices; ++i) ok += fmt::format(" {}", i + 1);
    Scene t;
    parseMtl(kMtl, "m.mtl", t);
    parseObj(ok + "\n", "disc.obj", {}, t);
    ASSERT_EQ(t.patches.size(), 1u);
    EXPECT_EQ(t.patches[0].vertices.size(), kMaxPolygonVertices);
}

TEST(BadInput, OverlongLineIsRefused) {
    Scene s;
    const std::string text = "v 0 0 0\n# " + std::string(kMaxLineBytes, 'x') + "\n";
    try {
        parseObj(text, "long.obj", {}, s);
        FAIL();
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("long.obj:2: line longer than"), std::string::npos)
            << e.what();
    }
}

TEST(BadInput, DeviceAndSymlinkLoopAreNamed) {
    TempDir d("dev");
    fs::create_symlink("/dev/zero", d.path / "zero.obj");
    EXPECT_NE(loadError((d.path / "zero.obj").string()).find("binary data"), std::string::npos);
    fs::create_symlink(d.path / "b.obj", d.path / "a.obj");
    fs::create_symlink(d.path / "a.obj", d.path / "b.obj");
    EXPECT_NE(loadError((d.path / "a.obj").string()).find("symlink loop"), std::string::npos)
        << loadError((d.path / "a.obj").string());
    fs::create_symlink(d.path / "d", d.path / "c");
    fs::create_symlink(d.path / "c", d.path / "d");
    EXPECT_NE(loadError((d.path / "c").string()).find("symlink loop"), std::string::npos)
        << loadError((d.path / "c").string());
}

TEST(BadInput, ConcavePolygonIsSplitWithAWarning) {
    Scene s;
    parseMtl(kMtl, "m.mtl", s);
    parseObj("usemtl light\nv 0 0 0\nv 2 0 0\nv 2 1 0\nv 1 1 0\nv 1 2 0\nv 0 2 0\nf 1 2 3 4 5 6\n",
             "l.obj", {}, s);
    EXPECT_EQ(s.patches.size(), 4u);
    ASSERT_EQ(s.warnings.size(), 1u);
    EXPECT_NE(s.warnings[0].find("l.obj:8: concave polygon split into triangles"),
              std::string::npos)
        << s.warnings[0];
}

TEST(BadInput, MaterialLibrariesStayInTheSceneFolder) {
    TempDir d("mtl");
    d.write("shared/m.mtl", kMtl);
    const std::string face = "usemtl light\nv 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 3\n";
    d.write("scene/a.obj", "mtllib ../shared/m.mtl\n" + face);
    EXPECT_NE(loadError((d.path / "scene/a.obj").string()).find("outside the scene's folder"),
              std::string::npos);
    // A symlink inside the folder that leads out of it is outside too.
    fs::create_symlink(d.path / "shared/m.mtl", d.path / "scene/link.mtl");
    d.write("scene/b.obj", "mtllib link.mtl\n" + face);
    EXPECT_NE(loadError((d.path / "scene/b.obj").string()).find("outside the scene's folder"),
              std::string::npos);
    // A scene file may allow it, and one in the folder above covers both.
    d.write("scene/c.toml", "[[mesh]]\nfile = \"a.obj\"\nmtllib_anywhere = true\n");
    EXPECT_EQ(loadError((d.path / "scene/c.toml").string()), "");
    d.write("top.toml", "[[mesh]]\nfile = \"scene/a.obj\"\n");
    EXPECT_EQ(loadError((d.path / "top.toml").string()), "");
}

TEST(BadInput, TwoMeshesMayShareAMaterialLibrary) {
    TempDir d("share");
    d.write("m.mtl", kMtl);
    d.write("a.obj", "mtllib m.mtl\nusemtl light\nv 0 0 0\nv 1 0 0\nv 1 1 0\nf 1 2 3\n");
    d.write("b.obj", "mtllib ./m.mtl\nusemtl light\nv 0 0 1\nv 1 0 1\nv 1 1 1\nf 1 2 3\n");
    d.write("s.toml", "[[mesh]]\nfile = \"a.obj\"\n[[mesh]]\nfile = \"b.obj\"\n");
    const SceneSource src = loadSceneSource((d.path / "s.toml").string());
    EXPECT_EQ(src.scene.patches.size(), 2u);
    EXPECT_EQ(src.scene.materials.size(), 1u);
}
