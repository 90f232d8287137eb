// Hanrahan et al. 1991: at a fixed epsilon the number of links grows about
// linearly with the size of the scene (k^2 initial interactions between k
// patches, plus O(n) from refinement), unlike the n^2 of a uniform mesh.
#include <hrad/core/builtin_scenes.h>
#include <hrad/core/visibility.h>
#include <hrad/hierarchy/hierarchical_method.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

using namespace hrad;
using namespace hrad::hierarchy;

TEST(LinkScaling, NearlyLinearInSceneSize) {
    std::vector<double> lp, ll;
    for (int k : {4, 8, 16, 32, 64}) {
        const Scene scene = roomWithBoxes(k);
        const Visibility vis(scene);
        HierarchicalOptions o;
        o.boundsEpsilon = 4e-4;
        const MeshSolution m = solveHierarchical(scene, vis, o);
        const double links = m.stats["links"]["total"].get<double>();
        std::printf(
            "[ scaling ] k %2d: %zu patches, %.0f links (%zu initial interactions), %zu leaves\n",
            k, scene.patches.size(), links, m.stats["links"]["initial"].get<std::size_t>(),
            m.size());
        lp.push_back(std::log(double(scene.patches.size())));
        ll.push_back(std::log(links));
    }
    // Least-squares slope of log links against log patches.
    double mx = 0, my = 0;
    for (std::size_t i = 0; i < lp.size(); ++i) {
        mx += lp[i];
        my += ll[i];
    }
    mx /= double(lp.size());
    my /= double(lp.size());
    double sxy = 0, sxx = 0;
    for (std::size_t i = 0; i < lp.size(); ++i) {
        sxy += (lp[i] - mx) * (ll[i] - my);
        sxx += (lp[i] - mx) * (lp[i] - mx);
    }
    const double slope = sxy / sxx;
    std::printf("[ scaling ] log-log slope of links against patches: %.3f\n", slope);
    EXPECT_LE(slope, 1.3);
    EXPECT_GT(slope, 0.0);  // it does grow
}
