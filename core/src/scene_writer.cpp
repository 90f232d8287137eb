#include <hrad/core/error.h>
#include <hrad/core/mgf_color.h>
#include <hrad/core/mgf_loader.h>
#include <hrad/core/scene_writer.h>

#include <fmt/os.h>

#include <map>

namespace hrad {

namespace {

fmt::ostream openOut(const std::filesystem::path& path) {
    try {
        return fmt::output_file(path.string());
    } catch (const std::exception& e) {
        throw Error(fmt::format("{}: cannot write: {}", path.string(), e.what()));
    }
}

std::vector<std::string> splitPath(const std::string& s) {
    std::vector<std::string> out;
    std::size_t b = 0;
    while (b <= s.size()) {
        const std::size_t e = std::min(s.find('/', b), s.size());
        if (e > b) out.push_back(s.substr(b, e - b));
        b = e + 1;
    }
    return out;
}

/// "cxy x y" and the luminance of a linear RGB colour; neutral for black.
std::pair<std::string, double> mgfColour(Color rgb) {
    const Vec3 xyz = linearRgbToXyz(rgb);
    const double s = xyz.x + xyz.y + xyz.z;
    if (!(xyz.y > 0) || !(s > 0)) return {"cxy 0.333333333333333333 0.333333333333333333", 0.0};
    return {fmt::format("cxy {:.17g} {:.17g}", xyz.x / s, xyz.y / s), xyz.y};
}

}  // namespace

std::vector<std::string> writeObj(const Scene& scene, const std::filesystem::path& path,
                                  const std::string& comment) {
    std::filesystem::path mtl = path;
    mtl.replace_extension(".mtl");
    std::vector<std::string> twoSided;
    {
        auto out = openOut(mtl);
        if (!comment.empty()) out.print("# {}\n", comment);
        for (const Material& m : scene.materials) {
            out.print("newmtl {}\nKd {:.17g} {:.17g} {:.17g}\n", m.name, m.reflectance.x,
                      m.reflectance.y, m.reflectance.z);
            if (m.isEmitter())
                out.print("Ke {:.17g} {:.17g} {:.17g}\n", m.emission.x, m.emission.y, m.emission.z);
            out.print("\n");
            if (m.twoSided) twoSided.push_back(m.name);
        }
    }
    auto out = openOut(path);
    if (!comment.empty()) out.print("# {}\n", comment);
    out.print("mtllib {}\n", mtl.filename().string());
    int group = -1, material = -1;
    std::size_t nv = 0;
    for (const Patch& p : scene.patches) {
        if (p.group != group && p.group >= 0) out.print("o {}\n", scene.groups[p.group]);
        group = p.group;
        if (p.material != material) out.print("usemtl {}\n", scene.materials[p.material].name);
        material = p.material;
        for (const Vec3& v : p.vertices) out.print("v {:.17g} {:.17g} {:.17g}\n", v.x, v.y, v.z);
        out.print("f");
        for (std::size_t k = 0; k < p.vertices.size(); ++k) out.print(" {}", nv + k + 1);
        out.print("\n");
        nv += p.vertices.size();
    }
    return twoSided;
}

void writeMgf(const Scene& scene, const std::filesystem::path& path, const std::string& comment) {
    auto out = openOut(path);
    if (!comment.empty()) out.print("# {}\n", comment);
    out.print(
        "# Materials: colour as CIE 1931 xy of hrad's linear RGB (Rec. 709 primaries, "
        "white E),\n# rd its luminance, ed the emitted exitance in lm/m^2 at {} lm/W.\n",
        kMgfWhiteEfficacy);
    for (const Material& m : scene.materials) {
        out.print("m {} =\n", m.name);
        const auto [rc, rd] = mgfColour(m.reflectance);
        out.print("\tc\n\t{}\n\trd {:.17g}\n", rc, rd);
        if (m.isEmitter()) {
            const auto [ec, ey] = mgfColour(m.emission);
            out.print("\tc\n\t{}\n\ted {:.17g}\n", ec, ey * kPi * kMgfWhiteEfficacy);
        }
        out.print("\tsides {}\n", m.twoSided ? 2 : 1);
    }
    out.print("c\n");
    std::map<std::tuple<double, double, double>, std::size_t> names;
    std::vector<std::string> open;
    int material = -1;
    for (const Patch& p : scene.patches) {
        const std::vector<std::string> want =
            p.group >= 0 ? splitPath(scene.groups[p.group]) : std::vector<std::string>{};
        std::size_t common = 0;
        while (common < open.size() && common < want.size() && open[common] == want[common])
            ++common;
        for (; open.size() > common; open.pop_back()) out.print("o\n");
        for (; open.size() < want.size(); open.push_back(want[open.size()]))
            out.print("o {}\n", want[open.size()]);
        if (p.material != material) out.print("m {}\n", scene.materials[p.material].name);
        material = p.material;
        std::vector<std::size_t> ids;
        for (const Vec3& v : p.vertices) {
            auto [it, added] = names.emplace(std::make_tuple(v.x, v.y, v.z), names.size() + 1);
            if (added)
                out.print("v v{} =\n\tp {:.17g} {:.17g} {:.17g}\n", it->second, v.x, v.y, v.z);
            ids.push_back(it->second);
        }
        out.print("f");
        for (std::size_t id : ids) out.print(" v{}", id);
        out.print("\n");
    }
    for (; !open.empty(); open.pop_back()) out.print("o\n");
}

}  // namespace hrad
