// Textured OBJ + MTL: each patch a polygon with texture coordinates into its
// chart, materials naming the PNG pages.
#include <hrad/core/error.h>
#include <hrad/core/output_dir.h>
#include <hrad/core/textured_export.h>

#include <cctype>
#include <map>
#include <set>
#include <utility>

namespace hrad {

Vec2 atlasTexCoord(const TextureAtlas& atlas, const TextureChart& chart, Vec2 uv) {
    const Image& page = atlas.pages[std::size_t(chart.page)];
    const Vec2 px = chart.pixelCoord(uv);
    return Vec2(px.x / page.width, px.y / page.height);
}

void writeTexturedObj(const std::filesystem::path& obj, const std::filesystem::path& mtl,
                      const Scene& scene, const TextureAtlas& atlas,
                      std::span<const std::string> pageFiles) {
    HRAD_ASSERT(pageFiles.size() == atlas.pages.size(), "one file name per page");
    // A name per scene material that MTL can hold (no blanks) and no other
    // material shares.
    auto noBlanks = [](std::string name) {
        for (char& ch : name)
            if (std::isspace(static_cast<unsigned char>(ch))) ch = '_';
        return name;
    };
    std::vector<std::string> base;
    std::set<std::string> taken;
    for (std::size_t k = 0; k < scene.materials.size(); ++k) {
        std::string name = noBlanks(scene.materials[k].name);
        if (name.empty() || !taken.insert(name).second) name = fmt::format("{}.{}", name, k);
        taken.insert(name);
        base.push_back(name);
    }
    // Materials in use: (scene material, page) -> MTL name.
    std::map<std::pair<int, int>, std::string> names;
    for (const TextureChart& c : atlas.charts) {
        const Patch& p = scene.patches[std::size_t(c.patch)];
        names.emplace(std::make_pair(p.material, c.page),
                      fmt::format("{}@page{}", base[std::size_t(p.material)], c.page));
    }
    fmt::memory_buffer m;
    fmt::format_to(std::back_inserter(m),
                   "# hrad radiosity textures: map_Kd is the lit colour (tone-mapped radiance),\n"
                   "# to be shown unlit; Kd and Ke are the scene's, so hrad reads this file\n"
                   "# back as the scene it came from.\n");
    for (const auto& [key, name] : names) {
        const Material& mat = scene.materials[std::size_t(key.first)];
        fmt::format_to(std::back_inserter(m),
                       "\nnewmtl {}\nKd {:.17g} {:.17g} {:.17g}\nKe {:.17g} {:.17g} {:.17g}\n"
                       "illum 0\nmap_Kd {}\n",
                       name, mat.reflectance.x, mat.reflectance.y, mat.reflectance.z,
                       mat.emission.x, mat.emission.y, mat.emission.z,
                       pageFiles[std::size_t(key.second)]);
    }
    writeTextFile(mtl, fmt::to_string(m));

    fmt::memory_buffer o;
    fmt::format_to(std::back_inserter(o), "# hrad radiosity textures, {} patches, {} pages\n",
                   scene.patches.size(), atlas.pages.size());
    fmt::format_to(std::back_inserter(o), "mtllib {}\n", mtl.filename().string());
    std::size_t nextVertex = 1;
    int group = -2;
    std::string material;
    for (std::size_t pi = 0; pi < scene.patches.size(); ++pi) {
        const Patch& p = scene.patches[pi];
        const TextureChart& c = atlas.charts[pi];
        if (p.group != group) {
            group = p.group;
            fmt::format_to(
                std::back_inserter(o), "g {}\n",
                group >= 0 ? noBlanks(scene.groups[std::size_t(group)]) : std::string("default"));
        }
        const std::string& name = names.at({p.material, c.page});
        if (name != material) {
            material = name;
            fmt::format_to(std::back_inserter(o), "usemtl {}\n", material);
        }
        for (std::size_t k = 0; k < p.vertices.size(); ++k) {
            const Vec3 v = p.vertices[k];
            const Vec2 t = atlasTexCoord(atlas, c, p.local[k]);
            fmt::format_to(std::back_inserter(o), "v {:.17g} {:.17g} {:.17g}\nvt {:.9g} {:.9g}\n",
                           v.x, v.y, v.z, t.x, 1.0 - t.y);
        }
        const Vec3 n = p.normal();
        fmt::format_to(std::back_inserter(o), "vn {:.9g} {:.9g} {:.9g}\nf", n.x, n.y, n.z);
        const std::size_t normal = pi + 1;
        for (std::size_t k = 0; k < p.vertices.size(); ++k)
            fmt::format_to(std::back_inserter(o), " {0}/{0}/{1}", nextVertex + k, normal);
        fmt::format_to(std::back_inserter(o), "\n");
        nextVertex += p.vertices.size();
    }
    writeTextFile(obj, fmt::to_string(o));
}

}  // namespace hrad
