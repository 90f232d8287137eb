// The linear push limits each link's fitted point-factor gradient so that
// the linear factor stays above -F over the receiver. Without the
// limiter, the thin elements in a corner of a room on plinths (as in the
// classic office2.mgf) got gradients whose linear push gained energy: the
// first pass ran into its sweep limit with the residual at 1e223.
#include <hrad/core/mgf_loader.h>
#include <hrad/core/visibility.h>
#include <hrad/hierarchy/hierarchical_method.h>

#include <gtest/gtest.h>

#include <string>

using namespace hrad;
using namespace hrad::hierarchy;

TEST(LinearPushLimiter, RoomOnPlinthsConvergesInItsFirstPass) {
    Scene scene;
    loadMgf(std::string(HRAD_TEST_DATA) + "/mgf/plinth_corner.mgf", scene);
    ASSERT_EQ(scene.patches.size(), 15u);
    const Visibility vis(scene);
    HierarchicalOptions opts;
    ASSERT_TRUE(opts.linearPush);
    opts.maxPasses = 1;
    opts.maxIterations = 200;
    opts.finalGather = false;
    const MeshSolution m = solveHierarchical(scene, vis, opts);
    // 33 sweeps to the default tolerance; without the limiter all of them
    // (1,000 sweeps: residual 1e223).
    EXPECT_LT(m.stats["iterations"].get<int>(), opts.maxIterations);
    EXPECT_LT(m.stats["residual"].get<double>(), 1e-5);
    EXPECT_LT(m.stats["energy_balance"]["relative_imbalance"].get<double>(), 1e-5);
    // A closed room: no surface brighter than the lamp's exitance over
    // 1 - rho for the largest reflectance, 0.8.
    double lamp = 0.0;
    for (int p = 0; p < int(scene.patches.size()); ++p)
        lamp = std::max(lamp, maxComponent(scene.exitance(p)));
    ASSERT_GT(lamp, 0.0);
    for (std::size_t i = 0; i < m.size(); ++i)
        EXPECT_LE(maxComponent(m.radiosity[i]), lamp / (1.0 - 0.8)) << "element " << i;
}
