#include <hrad/core/assimp_loader.h>

#include <hrad/core/error.h>

#include "polygon_input.h"

#include <assimp/material.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <fmt/format.h>
#include <assimp/Importer.hpp>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <map>
#include <string>
#include <vector>

namespace hrad {

namespace {

// Polygon formats whose faces make sense as radiosity patches. Formats of
// animation, point clouds or games (MD2, BVH, ...) are left out.
constexpr std::array<const char*, 11> kExtensions{".ply", ".stl", ".off", ".3ds", ".dae", ".gltf",
                                                  ".glb", ".fbx", ".lwo", ".ac",  ".x3d"};

std::string lower(std::string s) {
    for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

class Reader {
  public:
    Reader(const std::filesystem::path& path, Scene& scene, const ObjOptions& opts)
        : name_(path.string()), scene_(scene), opts_(opts) {}

    void read(const aiScene& s) {
        fileIndex_ = int(scene_.files.size());
        scene_.files.push_back(name_);
        const std::size_t before = scene_.patches.size();
        for (unsigned i = 0; i < s.mNumMaterials; ++i)
            materials_.push_back(material(*s.mMaterials[i]));
        node(s, *s.mRootNode, aiMatrix4x4());
        if (skipped_ > 0)
            warnInput(scene_, fmt::format("{}: {} point or line primitive(s) skipped (a radiosity "
                                          "scene is made of polygons)",
                                          name_, skipped_));
        if (defaultFaces_ > 0)
            warnInput(scene_, fmt::format("{}: {} face(s) without a material or vertex colours: "
                                          "using material 'default' (reflectance 0.5, no "
                                          "emission; a scene file's [materials.default] can "
                                          "change it)",
                                          name_, defaultFaces_));
        warnConcaveSplits(scene_, name_, split_);
        if (scene_.patches.size() == before)
            throw InputError(name_, 0, "no polygons in the file: the scene is empty");
    }

  private:
    /// An Assimp material as read, before it is used; isDefault marks
    /// Assimp's default material (the format has none).
    struct Source {
        bool isDefault = false;
        Material value;
    };

    Source material(const aiMaterial& m) {
        aiString n;
        m.Get(AI_MATKEY_NAME, n);
        const std::string mname = n.C_Str();
        Source s;
        if (mname.empty() || mname == AI_DEFAULT_MATERIAL_NAME) {
            s.isDefault = true;
            return s;
        }
        s.value.name = mname;
        aiColor3D kd(0, 0, 0), ke(0, 0, 0);
        m.Get(AI_MATKEY_COLOR_DIFFUSE, kd);
        m.Get(AI_MATKEY_COLOR_EMISSIVE, ke);
        int twoSided = 0;
        m.Get(AI_MATKEY_TWOSIDED, twoSided);
        s.value.reflectance = Color(kd.r, kd.g, kd.b);
        s.value.emission = Color(ke.r, ke.g, ke.b);
        s.value.twoSided = twoSided != 0;
        for (int c = 0; c < 3; ++c) {
            if (!(s.value.reflectance[c] >= 0 && s.value.reflectance[c] < 1))
                throw InputError(name_, 0,
                                 fmt::format("material '{}': diffuse colour {:g} in channel {} is "
                                             "outside [0,1) (a reflectance of 1 or more creates "
                                             "energy)",
                                             mname, s.value.reflectance[c], c));
            if (!(s.value.emission[c] >= 0))
                throw InputError(name_, 0,
                                 fmt::format("material '{}': emissive colour {:g} in channel {} "
                                             "is negative",
                                             mname, s.value.emission[c], c));
        }
        return s;
    }

    /// The scene's index of material `m`, added on first use (a material of
    /// the same name and values, e.g. from another file, is shared).
    int use(const Material& m) {
        auto it = used_.find(m.name);
        if (it != used_.end()) return it->second;
        int id = -1;
        std::string unique = m.name;
        for (int k = 2;; ++k) {
            auto same = std::find_if(scene_.materials.begin(), scene_.materials.end(),
                                     [&](const Material& o) { return o.name == unique; });
            if (same == scene_.materials.end()) break;
            if (same->reflectance == m.reflectance && same->emission == m.emission &&
                same->twoSided == m.twoSided) {
                id = int(same - scene_.materials.begin());
                break;
            }
            unique = fmt::format("{}.{}", m.name, k);
        }
        if (id < 0) {
            Material copy = m;
            copy.name = unique;
            scene_.materials.push_back(copy);
            id = int(scene_.materials.size()) - 1;
        }
        return used_[m.name] = id;
    }

    int group(const std::string& g) {
        if (g.empty()) return -1;
        for (std::size_t i = 0; i < scene_.groups.size(); ++i)
            if (scene_.groups[i] == g) return int(i);
        scene_.groups.push_back(g);
        return int(scene_.groups.size()) - 1;
    }

    void node(const aiScene& s, const aiNode& n, const aiMatrix4x4& parent) {
        const aiMatrix4x4 m = parent * n.mTransformation;
        for (unsigned k = 0; k < n.mNumMeshes; ++k) mesh(*s.mMeshes[n.mMeshes[k]], m, n);
        for (unsigned k = 0; k < n.mNumChildren; ++k) node(s, *n.mChildren[k], m);
    }

    void mesh(const aiMesh& me, const aiMatrix4x4& m, const aiNode& n) {
        const std::string meshName = me.mName.length ? me.mName.C_Str() : n.mName.C_Str();
        const int g = group(meshName);
        const bool mirror = m.Determinant() < 0;
        const Source& src = materials_.at(me.mMaterialIndex);
        const bool colours = me.HasVertexColors(0);
        std::vector<Vec3> poly;
        for (unsigned f = 0; f < me.mNumFaces; ++f) {
            const aiFace& face = me.mFaces[f];
            if (face.mNumIndices < 3) {
                ++skipped_;
                continue;
            }
            const std::string where = fmt::format(" (mesh '{}', face {})",
                                                  meshName.empty() ? "unnamed" : meshName, f + 1);
            if (face.mNumIndices > kMaxPolygonVertices)
                throw InputError(name_, 0,
                                 fmt::format("face with {} vertices: at most {} per polygon{}",
                                             face.mNumIndices, kMaxPolygonVertices, where));
            poly.clear();
            Color sum(0.0);
            for (unsigned i = 0; i < face.mNumIndices; ++i) {
                const unsigned vi = face.mIndices[i];
                const aiVector3D p = m * me.mVertices[vi];
                const Vec3 q(p.x, p.y, p.z);
                if (!isFinite(q) || std::abs(q.x) > kMaxCoordinate ||
                    std::abs(q.y) > kMaxCoordinate || std::abs(q.z) > kMaxCoordinate)
                    throw InputError(name_, 0,
                                     fmt::format("vertex coordinate not finite or beyond {:g}{}",
                                                 kMaxCoordinate, where));
                if (poly.empty() || poly.back() != q) poly.push_back(q);
                if (colours) {
                    const aiColor4D& c = me.mColors[0][vi];
                    sum += Color(c.r, c.g, c.b);
                }
            }
            while (poly.size() > 1 && poly.front() == poly.back()) poly.pop_back();
            if (poly.size() < 3)
                throw InputError(name_, 0, "polygon has fewer than 3 distinct vertices" + where);
            if (mirror) std::reverse(poly.begin(), poly.end());
            int mat;
            if (colours) {
                mat = use(colourMaterial(sum / double(face.mNumIndices), where));
            } else if (src.isDefault) {
                ++defaultFaces_;
                mat = use(Material{"default", Color(0.5)});
            } else {
                mat = use(src.value);
            }
            addInputPolygon(scene_, poly, mat, g, name_, 0, fileIndex_,
                            {opts_.planarityTolerance, opts_.minRelativeArea}, split_, where);
        }
    }

    /// The material of a face's mean vertex colour, read as 8 bits per
    /// channel (see the header).
    Material colourMaterial(Color c, const std::string& where) const {
        std::array<int, 3> b{};
        for (int k = 0; k < 3; ++k) {
            if (!(c[k] >= 0 && c[k] <= 1))
                throw InputError(name_, 0,
                                 fmt::format("vertex colour {:g} in channel {} is outside [0,1]{}",
                                             c[k], k, where));
            b[k] = int(std::lround(c[k] * 255));
        }
        Material m{fmt::format("color_{:02x}{:02x}{:02x}", b[0], b[1], b[2])};
        m.reflectance = Color((b[0] + 0.5) / 256, (b[1] + 0.5) / 256, (b[2] + 0.5) / 256);
        return m;
    }

    std::string name_;
    Scene& scene_;
    ObjOptions opts_;
    int fileIndex_ = -1;
    std::vector<Source> materials_;
    std::map<std::string, int> used_;
    PolygonSplitLog split_;
    long skipped_ = 0;
    long defaultFaces_ = 0;
};

}  // namespace

std::span<const char* const> assimpExtensions() {
    return kExtensions;
}

bool isAssimpPath(const std::filesystem::path& path) {
    const std::string ext = lower(path.extension().string());
    return std::any_of(kExtensions.begin(), kExtensions.end(),
                       [&](const char* e) { return ext == e; });
}

void loadAssimp(const std::filesystem::path& path, Scene& scene, const ObjOptions& opts) {
    const std::string name = path.string();
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) throw InputError(name, 0, "scene file not found");
    if (!std::filesystem::is_regular_file(path, ec))
        throw InputError(name, 0, "scene file is not a regular file");
    Assimp::Importer importer;
    // No post-processing that changes geometry: the polygon intake does the
    // checks and splits, as for OBJ and MGF.
    const aiScene* s = importer.ReadFile(name, aiProcess_ValidateDataStructure);
    if (!s || !s->mRootNode || (s->mFlags & AI_SCENE_FLAGS_INCOMPLETE))
        throw InputError(name, 0,
                         fmt::format("cannot read it as {} ({}; Assimp gives no line numbers)",
                                     lower(path.extension().string()).substr(1),
                                     s ? "incomplete scene" : importer.GetErrorString()));
    Reader(path, scene, opts).read(*s);
}

}  // namespace hrad
