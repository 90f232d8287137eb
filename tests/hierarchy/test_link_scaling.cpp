// Hanrahan et al. 1991: at a fixed epsilon the number of links grows about
// linearly with the size of the scene (k^2 initial interactions between k
// patches, plus O(n) from refinement), unlike the n^2 of a uniform mesh.
#include <hrad/core/visibility.h>
#include <hrad/hierarchy/hierarchical_method.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

using namespace hrad;

namespace {

void addQuad(Scene& s, Vec3 o, Vec3 u, Vec3 v, int material) {
    s.addPatch({o, o + u, o + u + v, o + v}, material);
}

/// A room 8 x 3 x 8 with a 4 x 4 light in a hole of the ceiling and k
/// identical boxes (0.4 on a side, open at the bottom) spread over an 8 x 8
/// grid of places in bit-reversed order, so that any k is spread evenly.
Scene roomWithBoxes(int k) {
    Scene s;
    s.materials.push_back(Material{"white", Color(0.7), Color(0.0)});
    s.materials.push_back(Material{"light", Color(0.0), Color(2.0)});
    s.materials.push_back(Material{"box", Color(0.5, 0.6, 0.7), Color(0.0)});
    const double w = 8.0, h = 3.0;
    addQuad(s, {0, 0, 0}, {0, 0, w}, {w, 0, 0}, 0);  // floor
    addQuad(s, {0, 0, 0}, {w, 0, 0}, {0, h, 0}, 0);
    addQuad(s, {0, 0, w}, {0, h, 0}, {w, 0, 0}, 0);
    addQuad(s, {0, 0, 0}, {0, h, 0}, {0, 0, w}, 0);
    addQuad(s, {w, 0, 0}, {0, 0, w}, {0, h, 0}, 0);
    const double l0 = 2.0, l1 = 6.0;
    addQuad(s, {0, h, 0}, {w, 0, 0}, {0, 0, l0}, 0);
    addQuad(s, {0, h, l1}, {w, 0, 0}, {0, 0, w - l1}, 0);
    addQuad(s, {0, h, l0}, {l0, 0, 0}, {0, 0, l1 - l0}, 0);
    addQuad(s, {l1, h, l0}, {w - l1, 0, 0}, {0, 0, l1 - l0}, 0);
    addQuad(s, {l0, h, l0}, {l1 - l0, 0, 0}, {0, 0, l1 - l0}, 1);
    auto reverse6 = [](int i) {
        int r = 0;
        for (int b = 0; b < 6; ++b) r |= ((i >> b) & 1) << (5 - b);
        return r;
    };
    const double a = 0.4;
    for (int i = 0; i < k; ++i) {
        const int cell = reverse6(i);
        const double x0 = 0.8 + (cell % 8) * 0.9, z0 = 0.8 + (cell / 8) * 0.9;
        const double x1 = x0 + a, z1 = z0 + a;
        addQuad(s, {x0, a, z0}, {0, 0, a}, {a, 0, 0}, 2);  // top
        addQuad(s, {x0, 0, z0}, {0, a, 0}, {a, 0, 0}, 2);  // z = z0, -z
        addQuad(s, {x0, 0, z1}, {a, 0, 0}, {0, a, 0}, 2);  // z = z1, +z
        addQuad(s, {x0, 0, z0}, {0, 0, a}, {0, a, 0}, 2);  // x = x0, -x
        addQuad(s, {x1, 0, z0}, {0, a, 0}, {0, 0, a}, 2);  // x = x1, +x
    }
    return s;
}

}  // namespace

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
