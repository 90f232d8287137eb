// The Cornell box in MGF (experiments/scenes/cornell_box.mgf, written by
// `hrad convert cornell`) solves to the same radiosities as the built-in OBJ.
#include <hrad/core/builtin_scenes.h>
#include <hrad/core/scene_file.h>
#include <hrad/core/visibility.h>
#include <hrad/solvers/uniform_method.h>

#include <gtest/gtest.h>

#include "uniform_difference.h"

using namespace hrad;
using namespace hrad::solvers;

TEST(MgfCornell, SameSolutionAsTheObjBox) {
    const Scene obj = builtinScene("cornell");
    const Scene mgf = loadSceneSource(std::string(HRAD_SCENES) + "/cornell_box.mgf").scene;
    ASSERT_EQ(mgf.patches.size(), obj.patches.size());
    EXPECT_LE(test::uniformRelativeDifference(obj, mgf), 1e-3);
}
