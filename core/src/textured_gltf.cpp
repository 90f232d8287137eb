// Textured glTF 2.0 through tinygltf (the only tinygltf unit): one unlit
// material (KHR_materials_unlit) per atlas page.
#include <hrad/core/error.h>
#include <hrad/core/textured_export.h>

#include <tiny_gltf.h>

#include <cstring>
#include <limits>

namespace hrad {

namespace {

// Appends `data` to the buffer, 4-byte aligned, as a new buffer view.
template <class T>
int addView(tinygltf::Model& m, const std::vector<T>& data, int target) {
    std::vector<unsigned char>& bytes = m.buffers[0].data;
    while (bytes.size() % 4 != 0) bytes.push_back(0);
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = bytes.size();
    view.byteLength = data.size() * sizeof(T);
    view.target = target;
    const std::size_t at = bytes.size();
    bytes.resize(at + view.byteLength);
    if (!data.empty()) std::memcpy(bytes.data() + at, data.data(), view.byteLength);
    m.bufferViews.push_back(view);
    return int(m.bufferViews.size()) - 1;
}

int addAccessor(tinygltf::Model& m, int view, int componentType, int type, std::size_t count,
                std::vector<double> lo = {}, std::vector<double> hi = {}) {
    tinygltf::Accessor a;
    a.bufferView = view;
    a.componentType = componentType;
    a.type = type;
    a.count = count;
    a.minValues = std::move(lo);
    a.maxValues = std::move(hi);
    m.accessors.push_back(a);
    return int(m.accessors.size()) - 1;
}

}  // namespace

void writeTexturedGltf(const std::filesystem::path& gltf, const std::filesystem::path& bin,
                       const Scene& scene, const TextureAtlas& atlas,
                       std::span<const std::string> pageFiles) {
    HRAD_ASSERT(pageFiles.size() == atlas.pages.size(), "one file name per page");
    tinygltf::Model m;
    m.asset.version = "2.0";
    m.asset.generator = "hrad";
    m.extensionsUsed.push_back("KHR_materials_unlit");
    m.buffers.emplace_back();
    m.buffers[0].uri = bin.filename().string();

    tinygltf::Sampler sampler;
    sampler.magFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
    sampler.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
    sampler.wrapS = TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
    sampler.wrapT = TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
    m.samplers.push_back(sampler);

    tinygltf::Mesh mesh;
    mesh.name = "radiosity";
    for (std::size_t page = 0; page < atlas.pages.size(); ++page) {
        tinygltf::Image image;
        image.uri = pageFiles[page];
        image.mimeType = "image/png";
        m.images.push_back(image);
        tinygltf::Texture texture;
        texture.source = int(page);
        texture.sampler = 0;
        m.textures.push_back(texture);
        tinygltf::Material mat;
        mat.name = fmt::format("page{}", page);
        mat.pbrMetallicRoughness.baseColorTexture.index = int(page);
        mat.pbrMetallicRoughness.metallicFactor = 0.0;
        mat.pbrMetallicRoughness.roughnessFactor = 1.0;
        mat.extensions["KHR_materials_unlit"] = tinygltf::Value(tinygltf::Value::Object{});
        m.materials.push_back(mat);

        std::vector<float> pos, nrm, tex;
        std::vector<std::uint32_t> idx;
        std::vector<double> lo(3, std::numeric_limits<double>::max()),
            hi(3, std::numeric_limits<double>::lowest());
        for (const TextureChart& c : atlas.charts) {
            if (std::size_t(c.page) != page) continue;
            const Patch& p = scene.patches[std::size_t(c.patch)];
            const auto first = std::uint32_t(pos.size() / 3);
            for (std::size_t k = 0; k < p.vertices.size(); ++k) {
                const Vec3 v = p.vertices[k];
                const Vec2 t = atlasTexCoord(atlas, c, p.local[k]);
                for (int a = 0; a < 3; ++a) {
                    const auto f = float(v[a]);
                    pos.push_back(f);
                    nrm.push_back(float(p.normal()[a]));
                    lo[std::size_t(a)] = std::min(lo[std::size_t(a)], double(f));
                    hi[std::size_t(a)] = std::max(hi[std::size_t(a)], double(f));
                }
                tex.push_back(float(t.x));
                tex.push_back(float(t.y));
            }
            // Patches are convex: a fan from the first corner.
            for (std::uint32_t k = 1; k + 1 < p.vertices.size(); ++k)
                idx.insert(idx.end(), {first, first + k, first + k + 1});
        }
        if (idx.empty()) continue;
        tinygltf::Primitive prim;
        prim.mode = TINYGLTF_MODE_TRIANGLES;
        prim.material = int(page);
        const std::size_t n = pos.size() / 3;
        prim.attributes["POSITION"] =
            addAccessor(m, addView(m, pos, TINYGLTF_TARGET_ARRAY_BUFFER),
                        TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, n, lo, hi);
        prim.attributes["NORMAL"] =
            addAccessor(m, addView(m, nrm, TINYGLTF_TARGET_ARRAY_BUFFER),
                        TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, n);
        prim.attributes["TEXCOORD_0"] =
            addAccessor(m, addView(m, tex, TINYGLTF_TARGET_ARRAY_BUFFER),
                        TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC2, n);
        prim.indices =
            addAccessor(m, addView(m, idx, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER),
                        TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, idx.size());
        mesh.primitives.push_back(prim);
    }
    m.buffers[0].data.resize((m.buffers[0].data.size() + 3) / 4 * 4, 0);
    m.meshes.push_back(mesh);
    tinygltf::Node node;
    node.mesh = 0;
    node.name = "scene";
    m.nodes.push_back(node);
    tinygltf::Scene s;
    s.nodes.push_back(0);
    m.scenes.push_back(s);
    m.defaultScene = 0;

    tinygltf::TinyGLTF writer;
    // The pages are written by the caller; tinygltf keeps their URIs.
    writer.SetImageWriter(nullptr, nullptr);
    if (!writer.WriteGltfSceneToFile(&m, gltf.string(), false, false, true, false))
        throw Error(fmt::format("{}: cannot write the glTF file", gltf.string()));
    std::error_code ec;
    if (bin.parent_path() != gltf.parent_path() || !std::filesystem::exists(bin, ec))
        throw Error(fmt::format("{}: the glTF buffer was not written beside {}", bin.string(),
                                gltf.string()));
}

}  // namespace hrad
