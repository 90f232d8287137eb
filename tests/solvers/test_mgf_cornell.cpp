// The Cornell box in MGF (experiments/scenes/cornell_box.mgf, written by
// `hrad convert cornell`) solves to the same radiosities as the built-in OBJ.
#include <hrad/core/builtin_scenes.h>
#include <hrad/core/scene_file.h>
#include <hrad/core/visibility.h>
#include <hrad/solvers/uniform_method.h>

#include <gtest/gtest.h>

using namespace hrad;

TEST(MgfCornell, SameSolutionAsTheObjBox) {
    const Scene obj = builtinScene("cornell");
    const Scene mgf = loadSceneSource(std::string(HRAD_SCENES) + "/cornell_box.mgf").scene;
    ASSERT_EQ(mgf.patches.size(), obj.patches.size());
    UniformMethodOptions o;
    o.mesh.elementsPerPatch = 4;
    const MeshSolution a = solveUniform(obj, Visibility(obj), o);
    const MeshSolution b = solveUniform(mgf, Visibility(mgf), o);
    ASSERT_EQ(a.size(), b.size());
    double diff = 0, norm = 0;
    for (std::size_t e = 0; e < a.size(); ++e) {
        const Color d = a.radiosity[e] - b.radiosity[e];
        diff += a.area[e] * glm::dot(d, d);
        norm += a.area[e] * glm::dot(a.radiosity[e], a.radiosity[e]);
    }
    ASSERT_GT(norm, 0);
    EXPECT_LE(std::sqrt(diff / norm), 1e-3);
}
