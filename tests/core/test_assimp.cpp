// Formats read through Assimp (core/src/assimp_loader.cpp): PLY in ASCII and
// binary, with the shared polygon checks and the material mapping.
#include <hrad/core/assimp_loader.h>
#include <hrad/core/error.h>
#include <hrad/core/scene_file.h>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <assimp/Importer.hpp>
#include "temp_files.h"

#include <unistd.h>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>

using namespace hrad;
namespace fs = std::filesystem;

namespace {

struct Face {
    std::vector<Vec3> v;
    std::array<int, 3> rgb;
};

/// Two walls meeting at a right angle, 1 x 1 each, plus a small square
/// light: a red wall (x = 0), a grey floor (y = 0), a white light above.
std::vector<Face> twoWalls() {
    return {
        {{{0, 0, 0}, {0, 1, 0}, {0, 1, 1}, {0, 0, 1}}, {200, 20, 20}},
        {{{0, 0, 0}, {0, 0, 1}, {1, 0, 1}, {1, 0, 0}}, {128, 128, 128}},
        {{{0.4, 0.9, 0.4}, {0.6, 0.9, 0.4}, {0.6, 0.9, 0.6}, {0.4, 0.9, 0.6}}, {255, 255, 255}},
    };
}

/// A PLY file of `faces`, every face with its own vertices and colour.
std::string ply(const std::vector<Face>& faces, bool binary) {
    std::size_t nv = 0;
    for (const Face& f : faces) nv += f.v.size();
    std::string s = fmt::format(
        "ply\nformat {} 1.0\ncomment hrad test\nelement vertex {}\nproperty float x\n"
        "property float y\nproperty float z\nproperty uchar red\nproperty uchar green\n"
        "property uchar blue\nelement face {}\nproperty list uchar int vertex_indices\n"
        "end_header\n",
        binary ? "binary_little_endian" : "ascii", nv, faces.size());
    auto put = [&](const void* p, std::size_t n) { s.append(static_cast<const char*>(p), n); };
    for (const Face& f : faces)
        for (const Vec3& p : f.v) {
            if (binary) {
                for (int k = 0; k < 3; ++k) {
                    const float x = float(p[k]);
                    put(&x, 4);
                }
                for (int c : f.rgb) {
                    const auto b = std::uint8_t(c);
                    put(&b, 1);
                }
            } else {
                s +=
                    fmt::format("{} {} {} {} {} {}\n", p.x, p.y, p.z, f.rgb[0], f.rgb[1], f.rgb[2]);
            }
        }
    int first = 0;
    for (const Face& f : faces) {
        if (binary) {
            const auto n = std::uint8_t(f.v.size());
            put(&n, 1);
            for (std::size_t i = 0; i < f.v.size(); ++i) {
                const std::int32_t k = first + int(i);
                put(&k, 4);
            }
        } else {
            s += fmt::format("{}", f.v.size());
            for (std::size_t i = 0; i < f.v.size(); ++i) s += fmt::format(" {}", first + i);
            s += '\n';
        }
        first += int(f.v.size());
    }
    return s;
}

class AssimpFiles : public hrad::test_files::TempFiles {
  protected:
    std::string error(const fs::path& p) {
        try {
            Scene s;
            loadAssimp(p, s);
        } catch (const InputError& e) {
            return e.what();
        }
        return "";
    }
};

void expectTwoWalls(const Scene& s) {
    ASSERT_EQ(s.patches.size(), 3u);
    const auto faces = twoWalls();
    for (std::size_t i = 0; i < faces.size(); ++i) {
        const Patch& p = s.patches[i];
        EXPECT_NEAR(p.area, i < 2 ? 1.0 : 0.04, 1e-6) << i;
        ASSERT_EQ(p.vertices.size(), 4u);
        for (int k = 0; k < 4; ++k)
            EXPECT_LT(glm::length(p.vertices[k] - faces[i].v[k]), 1e-6) << i << " " << k;
        // Counter-clockwise faces keep their orientation: the wall faces +x,
        // the floor +y, the light down.
        const Vec3 facing = i == 0 ? Vec3(1, 0, 0) : i == 1 ? Vec3(0, 1, 0) : Vec3(0, -1, 0);
        EXPECT_GT(glm::dot(p.normal(), facing), 0.999) << i;
        const Material& m = s.material(p);
        const auto& c = faces[i].rgb;
        EXPECT_EQ(m.name, fmt::format("color_{:02x}{:02x}{:02x}", c[0], c[1], c[2]));
        for (int k = 0; k < 3; ++k) EXPECT_DOUBLE_EQ(m.reflectance[k], (c[k] + 0.5) / 256);
        EXPECT_FALSE(m.twoSided);
    }
    EXPECT_EQ(s.materials.size(), 3u);
}

}  // namespace

TEST_F(AssimpFiles, AsciiPlyKeepsGeometryAndVertexColours) {
    Scene s;
    loadAssimp(write("walls.ply", ply(twoWalls(), false)), s);
    expectTwoWalls(s);
    EXPECT_EQ(s.files.back(), (dir_ / "walls.ply").string());
}

TEST_F(AssimpFiles, BinaryPlyReadsAsTheAsciiOne) {
    Scene s;
    loadAssimp(write("walls_bin.ply", ply(twoWalls(), true)), s);
    expectTwoWalls(s);
}

// Through a scene file: chosen by extension, and [materials] makes the light.
TEST_F(AssimpFiles, SceneFileSetsTheEmitterOfAPly) {
    write("walls.ply", ply(twoWalls(), true));
    const fs::path toml = write("walls.toml",
                                "[[mesh]]\nfile = \"walls.ply\"\n"
                                "[materials.color_ffffff]\n"
                                "reflectance = [0, 0, 0]\nemission = [5, 5, 5]\n");
    const Scene s = loadSceneSource(toml.string()).scene;
    ASSERT_EQ(s.patches.size(), 3u);
    EXPECT_TRUE(s.material(s.patches[2]).isEmitter());
    EXPECT_FALSE(s.material(s.patches[0]).isEmitter());
    const Scene direct = loadSceneSource((dir_ / "walls.ply").string()).scene;
    EXPECT_EQ(direct.patches.size(), 3u);
}

// The shared polygon intake: concave faces split with one warning; faces
// without colours get the 'default' material with one warning.
TEST_F(AssimpFiles, SharedChecksAndDefaultMaterial) {
    const std::string ell =
        "ply\nformat ascii 1.0\nelement vertex 6\nproperty float x\nproperty float y\n"
        "property float z\nelement face 2\nproperty list uchar int vertex_indices\nend_header\n"
        "0 0 0\n2 0 0\n2 1 0\n1 1 0\n1 2 0\n0 2 0\n6 0 1 2 3 4 5\n3 0 1 2\n";
    Scene s;
    loadAssimp(write("ell.ply", ell), s);
    EXPECT_EQ(s.patches.size(), 5u);  // 4 triangles of the L and the triangle
    EXPECT_EQ(hrad::test_files::countContaining(s.warnings, "concave polygon split into triangles"),
              1);
    EXPECT_EQ(hrad::test_files::countContaining(s.warnings, "using material 'default'"), 1);
    EXPECT_EQ(s.material(s.patches[0]).name, "default");
    EXPECT_DOUBLE_EQ(s.material(s.patches[0]).reflectance.x, 0.5);
}

// Bad files: one clear error naming the file (Assimp gives no line numbers).
TEST_F(AssimpFiles, BadPlyFilesNameTheFile) {
    const std::string head =
        "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
        "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
    const std::vector<std::pair<std::string, std::string>> cases{
        {"garbage\n", "cannot read it as ply"},
        {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n0\n",
         "cannot read it as ply"},
        {head + "0 0 0\n1 0 0\n2 0 0\n3 0 1 2\n", "polygon has zero or near-zero area"},
        {head + "0 0 0\n1 0 0\n0 1 0\n3 0 1 1\n", "fewer than 3 distinct vertices"},
        {head + "0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n", "cannot read it as ply"},
        {head + "0 0 0\n1e31 0 0\n0 1 0\n3 0 1 2\n", "beyond"},
    };
    int k = 0;
    for (const auto& [text, want] : cases) {
        const fs::path p = write(fmt::format("bad{}.ply", k++), text);
        const std::string e = error(p);
        EXPECT_EQ(e.rfind(p.string() + ": ", 0), 0u) << e;
        EXPECT_NE(e.find(want), std::string::npos) << "want '" << want << "', got '" << e << "'";
    }
    EXPECT_NE(error(dir_ / "missing.ply").find("scene file not found"), std::string::npos);
}

// Every extension routed to Assimp is one the installed Assimp reads.
TEST(AssimpFormats, EveryExtensionIsSupported) {
    Assimp::Importer importer;
    for (const char* ext : assimpExtensions()) {
        EXPECT_TRUE(importer.IsExtensionSupported(ext)) << ext;
        EXPECT_TRUE(isAssimpPath(std::string("a") + ext));
    }
    EXPECT_TRUE(isAssimpPath("A.PLY"));
    EXPECT_FALSE(isAssimpPath("a.obj"));
    EXPECT_FALSE(isAssimpPath("a.mgf"));
}
