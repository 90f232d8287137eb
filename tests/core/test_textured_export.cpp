// Textured OBJ + MTL and glTF: written files reload (hrad's OBJ loader,
// tinygltf's loader) with the same geometry, and name texture files present.
#include "temp_files.h"

#include <hrad/core/builtin_scenes.h>
#include <hrad/core/image.h>
#include <hrad/core/obj_loader.h>
#include <hrad/core/textured_export.h>

#include <tiny_gltf.h>

#include <cstring>

namespace hrad {
namespace {

namespace fs = std::filesystem;

class TexturedExport : public test_files::TempFiles {
  protected:
    Scene scene = builtinScene("cornell");
    TextureAtlas atlas;
    std::vector<std::string> pageFiles;

    void SetUp() override {
        TempFiles::SetUp();
        // A field with structure, so that the pages are not blank.
        const PatchFieldFn field = [this](int patch, Vec2 uv) {
            const Vec3 p = scene.patches[std::size_t(patch)].frame.toWorld(uv);
            return Color(p.x, p.y, p.z) / 600.0;
        };
        // Small pages: several of them, so materials span pages.
        atlas = bakeTextureAtlas(scene, field, {0.006, 2, 256});
        ASSERT_GT(atlas.pages.size(), 1u);
        for (std::size_t k = 0; k < atlas.pages.size(); ++k) {
            pageFiles.push_back(fmt::format("page_{}.png", k));
            writePng(dir_ / pageFiles.back(), atlas.pages[k]);
        }
    }
};

TEST_F(TexturedExport, ObjReloadsAsTheSameScene) {
    writeTexturedObj(dir_ / "scene.obj", dir_ / "scene.mtl", scene, atlas, pageFiles);
    Scene back;
    loadObj(dir_ / "scene.obj", back);
    ASSERT_EQ(back.patches.size(), scene.patches.size());
    for (std::size_t p = 0; p < scene.patches.size(); ++p) {
        const Patch& a = scene.patches[p];
        const Patch& b = back.patches[p];
        ASSERT_EQ(a.vertices.size(), b.vertices.size()) << p;
        // The loader puts corners on their polygon's plane: equal to rounding.
        for (std::size_t k = 0; k < a.vertices.size(); ++k)
            EXPECT_LT(glm::length(a.vertices[k] - b.vertices[k]), 1e-12 * scene.diameter()) << p;
        EXPECT_NEAR(a.area, b.area, 1e-12 * a.area);
        EXPECT_EQ(scene.material(a).reflectance, back.material(b).reflectance) << p;
        EXPECT_EQ(scene.material(a).emission, back.material(b).emission) << p;
    }
    // Every map_Kd names a page that exists, and every page is named.
    std::ifstream mtl(dir_ / "scene.mtl");
    std::set<std::string> maps;
    for (std::string line; std::getline(mtl, line);)
        if (line.rfind("map_Kd ", 0) == 0) maps.insert(line.substr(7));
    EXPECT_EQ(maps, std::set<std::string>(pageFiles.begin(), pageFiles.end()));
    for (const std::string& f : maps) EXPECT_TRUE(fs::is_regular_file(dir_ / f)) << f;
    // Texture coordinates: vt of each corner is its chart's, in OBJ's v-up.
    std::ifstream obj(dir_ / "scene.obj");
    std::vector<Vec2> vt;
    for (std::string line; std::getline(obj, line);)
        if (line.rfind("vt ", 0) == 0) {
            Vec2 t;
            std::sscanf(line.c_str(), "vt %lf %lf", &t.x, &t.y);
            vt.push_back(t);
        }
    std::size_t k = 0;
    for (const Patch& p : scene.patches)
        for (const Vec2& q : p.local) {
            ASSERT_LT(k, vt.size());
            const Vec2 want =
                atlasTexCoord(atlas, atlas.charts[std::size_t(&p - scene.patches.data())], q);
            EXPECT_NEAR(vt[k].x, want.x, 1e-8);
            EXPECT_NEAR(vt[k].y, 1.0 - want.y, 1e-8);
            ++k;
        }
    EXPECT_EQ(k, vt.size());
}

TEST_F(TexturedExport, GltfReloadsWithTheSameGeometryAndUnlitTextures) {
    writeTexturedGltf(dir_ / "scene.gltf", dir_ / "scene.bin", scene, atlas, pageFiles);
    ASSERT_TRUE(fs::is_regular_file(dir_ / "scene.bin"));
    tinygltf::TinyGLTF loader;
    tinygltf::Model m;
    std::string err, warn;
    ASSERT_TRUE(loader.LoadASCIIFromFile(&m, &err, &warn, (dir_ / "scene.gltf").string())) << err;
    EXPECT_TRUE(err.empty()) << err;
    ASSERT_EQ(m.images.size(), atlas.pages.size());
    for (std::size_t k = 0; k < m.images.size(); ++k) {
        EXPECT_EQ(m.images[k].uri, pageFiles[k]);
        // The loader read the PNG: its size is the page's.
        EXPECT_EQ(m.images[k].width, atlas.pages[k].width);
        EXPECT_EQ(m.images[k].height, atlas.pages[k].height);
    }
    ASSERT_EQ(m.materials.size(), atlas.pages.size());
    for (const tinygltf::Material& mat : m.materials)
        EXPECT_TRUE(mat.extensions.count("KHR_materials_unlit")) << mat.name;
    EXPECT_NE(std::find(m.extensionsUsed.begin(), m.extensionsUsed.end(), "KHR_materials_unlit"),
              m.extensionsUsed.end());

    // Read back every triangle's corners and texture coordinates.
    auto floats = [&](int accessor, int comps) {
        const tinygltf::Accessor& a = m.accessors[std::size_t(accessor)];
        const tinygltf::BufferView& v = m.bufferViews[std::size_t(a.bufferView)];
        const unsigned char* d =
            m.buffers[std::size_t(v.buffer)].data.data() + v.byteOffset + a.byteOffset;
        std::vector<float> out(a.count * std::size_t(comps));
        std::memcpy(out.data(), d, out.size() * sizeof(float));
        return out;
    };
    double area = 0.0, wantArea = 0.0;
    std::size_t triangles = 0, wantTriangles = 0;
    for (const Patch& p : scene.patches) {
        wantArea += p.area;
        wantTriangles += p.vertices.size() - 2;
    }
    ASSERT_EQ(m.meshes.size(), 1u);
    for (const tinygltf::Primitive& prim : m.meshes[0].primitives) {
        const std::vector<float> pos = floats(prim.attributes.at("POSITION"), 3);
        const std::vector<float> tex = floats(prim.attributes.at("TEXCOORD_0"), 2);
        const tinygltf::Accessor& ia = m.accessors[std::size_t(prim.indices)];
        ASSERT_EQ(ia.componentType, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT);
        const tinygltf::BufferView& iv = m.bufferViews[std::size_t(ia.bufferView)];
        std::vector<std::uint32_t> idx(ia.count);
        std::memcpy(idx.data(), m.buffers[0].data.data() + iv.byteOffset, idx.size() * 4);
        for (std::size_t t = 0; t + 2 < idx.size(); t += 3) {
            Vec3 c[3];
            for (int k = 0; k < 3; ++k) {
                const std::size_t i = idx[t + std::size_t(k)];
                c[k] = Vec3(pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]);
                EXPECT_GE(tex[2 * i], 0.0f);
                EXPECT_LE(tex[2 * i], 1.0f);
                EXPECT_GE(tex[2 * i + 1], 0.0f);
                EXPECT_LE(tex[2 * i + 1], 1.0f);
            }
            area += 0.5 * glm::length(glm::cross(c[1] - c[0], c[2] - c[0]));
            ++triangles;
        }
    }
    EXPECT_EQ(triangles, wantTriangles);
    EXPECT_NEAR(area, wantArea, 1e-6 * wantArea);  // float positions
}

}  // namespace
}  // namespace hrad
