// Shaft culling and conservative kernel bounds.
#include <hrad/core/builtin_scenes.h>
#include <hrad/core/sampling.h>
#include <hrad/hierarchy/element_form_factor.h>
#include <hrad/hierarchy/kernel_bounds.h>
#include <hrad/hierarchy/shaft.h>

#include <gtest/gtest.h>

using namespace hrad;
using namespace hrad::hierarchy;

namespace {

std::vector<Vec3> square(Vec3 o, Vec3 u, Vec3 v) {
    return {o, o + u, o + u + v, o + v};
}

}  // namespace

TEST(Shaft, ContainsSegmentsBetweenPolygons) {
    const auto a = square({0, 0, 0}, {1, 0, 0}, {0, 1, 0});
    const auto b = square({0.5, -0.3, 2}, {0, 1.2, 0}, {0.7, 0, 0.4});
    Shaft sh;
    buildShaft(a, b, 1e-12, sh);
    Rng rng(3);
    PolygonSampler sa(a), sb(b);
    for (int i = 0; i < 1000; ++i) {
        const Vec3 x = sa.sample(rng.uniform(), rng.uniform());
        const Vec3 y = sb.sample(rng.uniform(), rng.uniform());
        const Vec3 m = x + rng.uniform() * (y - x);
        for (const Shaft::Plane& p : sh.planes) EXPECT_LE(glm::dot(p.n, m), p.d + 1e-9);
    }
}

TEST(Shaft, SeparatesOnlyPatchesOutside) {
    Scene s;
    s.materials.push_back(Material{"white", Color(0.5), Color(0.0)});
    s.addPatch(square({0, 0, 0}, {1, 0, 0}, {0, 1, 0}), 0);          // 0 floor, up
    s.addPatch(square({0, 0, 2}, {0, 1, 0}, {1, 0, 0}), 0);          // 1 ceiling, down
    s.addPatch(square({0.4, 0.4, 1}, {0.2, 0, 0}, {0, 0.2, 0}), 0);  // 2 blocker between
    s.addPatch(square({3, 0, 1}, {0.2, 0, 0}, {0, 0.2, 0}), 0);      // 3 off to the side
    s.addPatch(square({0, 0, 0}, {0, 0, 2}, {0, 1, 0}), 0);          // 4 wall on the hull
    const PatchBvh bvh(s);
    Shaft sh;
    buildShaft(s.patches[0].vertices, s.patches[1].vertices, 1e-12, sh);
    EXPECT_TRUE(bvh.mayBlock(sh, 0, 1));
    // Without the blocker only the side patch and the wall remain: neither enters.
    Scene s2 = s;
    s2.patches.erase(s2.patches.begin() + 2);
    const PatchBvh bvh2(s2);
    EXPECT_FALSE(bvh2.mayBlock(sh, 0, 1));
}

TEST(Shaft, FurnaceFacesSeeEachOtherUnblocked) {
    const Scene s = furnaceScene();
    const PatchBvh bvh(s);
    Shaft sh;
    for (int a = 0; a < 6; ++a)
        for (int b = 0; b < 6; ++b) {
            if (a == b) continue;
            buildShaft(s.patches[a].vertices, s.patches[b].vertices, 1e-12, sh);
            EXPECT_FALSE(bvh.mayBlock(sh, a, b)) << a << " " << b;
        }
}

TEST(KernelBounds, ConservativeRangeContainsLambert) {
    Rng rng(11);
    for (int trial = 0; trial < 200; ++trial) {
        const double h = 0.05 + 2.0 * rng.uniform();
        const auto r = square({0, 0, 0}, {0.3 + rng.uniform(), 0, 0}, {0, 0.3 + rng.uniform(), 0});
        const Vec3 o(rng.uniform() - 0.5, rng.uniform() - 0.5, h);
        const Vec3 u = glm::normalize(Vec3(0, 1, 0.5 * (rng.uniform() - 0.5)));
        const Vec3 v = glm::normalize(Vec3(1, 0, 0.5 * (rng.uniform() - 0.5)));
        const auto src = square(o, 0.5 * u, 0.5 * v);
        const Vec3 ns = glm::normalize(newellNormal(src));
        if (ns.z > -0.2) continue;
        const double as = polygonArea(src);
        const FormFactorRange fr = conservativeFormFactorRange(r, {0, 0, 1}, src, ns, as);
        PolygonSampler sr(r);
        for (int i = 0; i < 50; ++i) {
            const Vec3 x = sr.sample(rng.uniform(), rng.uniform());
            const double f = lambertFormFactor(x, {0, 0, 1}, src, ns);
            EXPECT_GE(f, fr.lo * (1 - 1e-9) - 1e-12) << trial;
            EXPECT_LE(f, fr.hi * (1 + 1e-9) + 1e-12) << trial;
        }
    }
}

TEST(KernelBounds, PolygonDistance) {
    const auto a = square({0, 0, 0}, {1, 0, 0}, {0, 1, 0});
    const auto b = square({2, 0, 1}, {0, 1, 0}, {1, 0, 0});
    EXPECT_NEAR(convexPolygonDistance(a, {0, 0, 1}, b, {0, 0, -1}), std::sqrt(2.0), 1e-12);
    const auto c = square({0, 0, 0}, {0, 1, 0}, {0, 0, 1});  // touches a along an edge
    EXPECT_NEAR(convexPolygonDistance(a, {0, 0, 1}, c, {1, 0, 0}), 0.0, 1e-12);
    EXPECT_NEAR(maxVertexDistance(a, b), std::sqrt(9.0 + 1.0 + 1.0), 1e-12);
}
