// The dark bias of the hierarchy in a room of boxes (issue 11): the side
// faces of room-boxes-50's boxes, lit mostly by the floor between the boxes,
// against path-traced points. Each link's visible fraction comes from 16
// shadow rays between area-uniform points; read as a ratio of kernel sums,
// those rays seldom sample the near floor in front of a face, where the
// kernel peaks and nothing is blocked, and the sides came out 13% too dark
// (19% relative L2). The difference estimator (weighted_visibility.h) is
// unbiased there.
#include <hrad/core/builtin_scenes.h>
#include <hrad/core/visibility.h>
#include <hrad/evaluation/reference_points.h>
#include <hrad/hierarchy/hierarchical_method.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

namespace hrad::hierarchy {
namespace {

TEST(HierarchicalRoomOfBoxes, BoxSidesAreNotDarkenedByTheLinkVisibility) {
    const Scene scene = builtinScene("room-boxes-50");
    const Visibility vis(scene);
    HierarchicalOptions o;
    o.boundsEpsilon = 1e-4;  // coarser than the default, for speed: 4 s
    const MeshSolution m = solveHierarchical(scene, vis, o);
    const evaluation::ReferenceInput ref = evaluation::referenceFromCsv(
        scene, std::string(HRAD_TEST_DATA) + "/room_boxes_50_sides_reference.csv");
    ASSERT_EQ(ref.points.size(), 400u);
    const evaluation::PointValues v = evaluation::evaluateAt(scene, m, ref.points);
    double diff = 0.0, sum = 0.0, sq = 0.0, sqRef = 0.0;
    for (std::size_t i = 0; i < ref.points.size(); ++i) {
        const double b = luminance(v.vertex[i]), r = luminance(ref.values[i]);
        diff += b - r;
        sum += r;
        sq += (b - r) * (b - r);
        sqRef += r * r;
    }
    const double bias = diff / sum, l2 = std::sqrt(sq / sqRef);
    std::printf("[ room-boxes-50 ] box sides: vertex relative L2 %.4f, mean signed error %.4f\n",
                l2, bias);
    // Measured: -5.2% and 7.7% (the ratio estimator: -13.4% and 18.9%). The
    // reference's own error of the sum is about 0.05%; the -4% left is not
    // from the link visibility (it does not move from 16 to 256 rays).
    EXPECT_NEAR(bias, 0.0, 0.06);
    EXPECT_LT(l2, 0.10);
}

}  // namespace
}  // namespace hrad::hierarchy
