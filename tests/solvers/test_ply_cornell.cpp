// The Cornell box written as a binary PLY (one colour per material, the
// materials set by a scene file) solves to the same radiosities as the
// built-in OBJ, up to Assimp's float coordinates: PLY geometry, winding and
// the scene-file route are right.
#include <hrad/core/builtin_scenes.h>
#include <hrad/core/scene_file.h>
#include <hrad/core/visibility.h>
#include <hrad/solvers/uniform_method.h>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include "uniform_difference.h"

#include <unistd.h>
#include <cstdint>
#include <filesystem>
#include <fstream>

using namespace hrad;
using namespace hrad::solvers;
namespace fs = std::filesystem;

TEST(PlyCornell, SameSolutionAsTheObjBox) {
    const Scene obj = builtinScene("cornell");
    const fs::path dir = fs::temp_directory_path() / fmt::format("hrad_ply_cornell_{}", ::getpid());
    fs::create_directories(dir);
    std::size_t nv = 0;
    for (const Patch& p : obj.patches) nv += p.vertices.size();
    std::string s = fmt::format(
        "ply\nformat binary_little_endian 1.0\nelement vertex {}\nproperty double x\n"
        "property double y\nproperty double z\nproperty uchar red\nproperty uchar green\n"
        "property uchar blue\nelement face {}\nproperty list uchar int vertex_indices\n"
        "end_header\n",
        nv, obj.patches.size());
    for (const Patch& p : obj.patches)
        for (const Vec3& v : p.vertices) {
            s.append(reinterpret_cast<const char*>(&v[0]), 3 * sizeof(double));
            const std::uint8_t rgb[3] = {std::uint8_t(p.material), 0, 0};
            s.append(reinterpret_cast<const char*>(rgb), 3);
        }
    std::int32_t first = 0;
    for (const Patch& p : obj.patches) {
        const auto n = std::uint8_t(p.vertices.size());
        s.push_back(char(n));
        for (std::int32_t i = 0; i < n; ++i) {
            const std::int32_t k = first + i;
            s.append(reinterpret_cast<const char*>(&k), 4);
        }
        first += n;
    }
    std::ofstream(dir / "box.ply", std::ios::binary) << s;
    std::string toml = "[[mesh]]\nfile = \"box.ply\"\n";
    for (std::size_t m = 0; m < obj.materials.size(); ++m) {
        const Material& mat = obj.materials[m];
        toml += fmt::format(
            "[materials.color_{:02x}0000]\nreflectance = [{:.17g}, {:.17g}, {:.17g}]\n"
            "emission = [{:.17g}, {:.17g}, {:.17g}]\ntwo_sided = {}\n",
            m, mat.reflectance.x, mat.reflectance.y, mat.reflectance.z, mat.emission.x,
            mat.emission.y, mat.emission.z, mat.twoSided);
    }
    std::ofstream(dir / "box.toml") << toml;
    const Scene ply = loadSceneSource((dir / "box.toml").string()).scene;
    fs::remove_all(dir);
    ASSERT_EQ(ply.patches.size(), obj.patches.size());
    // Assimp keeps coordinates in float (ai_real): the vertices move by up to
    // 6e-8 relative, the radiosities by as much.
    EXPECT_LE(test::uniformRelativeDifference(obj, ply), 1e-6);
}
