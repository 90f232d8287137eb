// Discontinuity meshing on a generated stress corpus: boxes resting on and
// floating over a floor under one or two area lights, with near-degenerate
// placements (edges nearly parallel to the emitter's edges, occluders almost
// touching the floor and each other, coplanar faces). For every scene: the
// segments and the display mesh are computed without a crash, the mesh is
// conforming and covers each patch's area to 1e-9 relative, and every solver
// that runs on it gives finite, non-negative radiosity.
#include <hrad/core/log.h>
#include <hrad/core/visibility.h>
#include <hrad/discontinuity/discontinuity.h>
#include <hrad/discontinuity/dm_mesh.h>
#include <hrad/hierarchy/hierarchical_method.h>
#include <hrad/methods/hierarchical_dm.h>

#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "../discontinuity/dm_checks.h"

namespace hrad {
using namespace hrad::hierarchy;
using namespace hrad::dm;
using namespace hrad::methods;
namespace {

constexpr int kScenes = 200;

/// An outward-facing box with footprint centre (cx, cy), half-sizes (hx, hy),
/// turned by `angle` about z, from z0 to z1; without its bottom face when it
/// rests on the floor.
void addBox(Scene& s, double cx, double cy, double hx, double hy, double angle, double z0,
            double z1, bool bottom, int material) {
    const double c = std::cos(angle), sn = std::sin(angle);
    auto at = [&](double x, double y, double z) {
        return Vec3{cx + c * x - sn * y, cy + sn * x + c * y, z};
    };
    const Vec3 v[8] = {at(-hx, -hy, z0), at(hx, -hy, z0), at(hx, hy, z0), at(-hx, hy, z0),
                       at(-hx, -hy, z1), at(hx, -hy, z1), at(hx, hy, z1), at(-hx, hy, z1)};
    const int faces[6][4] = {{4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5},
                             {2, 3, 7, 6}, {3, 0, 4, 7}, {0, 3, 2, 1}};
    for (int f = 0; f < (bottom ? 6 : 5); ++f)
        s.addPatch({v[faces[f][0]], v[faces[f][1]], v[faces[f][2]], v[faces[f][3]]}, material);
}

/// Scene `index` of the corpus; the same index always gives the same scene.
Scene stressScene(int index, std::string& description) {
    std::mt19937_64 rng(0x5eed0000u + std::uint64_t(index));
    std::uniform_real_distribution<double> u(0.0, 1.0);
    // Tiny perturbations, log-uniform between 1e-9 and 1e-3.
    auto tiny = [&] { return std::pow(10.0, -9.0 + 6.0 * u(rng)); };

    Scene s;
    s.materials.push_back(Material{"white", Color(0.6), Color(0.0)});
    s.materials.push_back(Material{"light", Color(0.0), Color(1.0)});
    s.addPatch(square(0, 0, 0, 3, 0, true), 0);

    const int lights = 1 + int(u(rng) < 0.4);
    const double lightAngle = u(rng) < 0.5 ? 0.0 : 0.5 * u(rng);
    for (int l = 0; l < lights; ++l) {
        const double cx = lights == 1 ? 0.0 : (l == 0 ? -1.2 : 1.2) + 0.2 * (u(rng) - 0.5);
        s.addPatch(square(cx, 0.3 * (u(rng) - 0.5), 4.0 - 0.5 * l * u(rng), 0.3 + 0.4 * u(rng),
                          lightAngle, false),
                   1);
    }

    const int boxes = 1 + int(4 * u(rng));
    description = fmt::format("scene {}: {} light(s), {} box(es):", index, lights, boxes);
    double prevX = -1.8, prevTop = 1.0;
    for (int b = 0; b < boxes; ++b) {
        const double hx = 0.15 + 0.25 * u(rng), hy = 0.15 + 0.35 * u(rng);
        // Edges nearly parallel to the emitter's (or exactly so), or turned.
        const double kind = u(rng);
        const double angle = kind < 0.4   ? lightAngle + (u(rng) < 0.5 ? tiny() : -tiny())
                             : kind < 0.6 ? lightAngle
                                          : 3.0 * u(rng);
        // Resting, floating, or almost touching the floor.
        const double placement = u(rng);
        const double z0 = placement < 0.45 ? 0.0 : placement < 0.7 ? tiny() : 0.2 + 1.2 * u(rng);
        // Coplanar tops: the same height as the previous box.
        const double z1 = u(rng) < 0.3 ? prevTop : z0 + 0.2 + 1.0 * u(rng);
        // Next to the previous box, almost touching it, or anywhere.
        const double spacing = u(rng);
        double cx = spacing < 0.3 ? prevX + 2 * hx + tiny() : -2.0 + 4.0 * u(rng);
        if (cx + hx > 2.8) cx = 2.8 - hx;
        const double cy = spacing < 0.3 ? 0.0 : -2.0 + 4.0 * u(rng);
        addBox(s, cx, cy, hx, hy, angle, z0, std::max(z1, z0 + 0.05), z0 > 0.0, 0);
        description +=
            fmt::format(" [{:.3g}, {:.3g}, h {:.3g}x{:.3g}, angle {:.3g}, z {:.3g}..{:.3g}]", cx,
                        cy, hx, hy, angle, z0, z1);
        prevX = cx + hx;
        prevTop = std::max(z1, z0 + 0.05);
    }
    return s;
}

/// A solver run on each stress scene, checked for finite, non-negative radiosity.
struct StressSolver {
    std::string name;
    /// The solutions to check (a method may give several meshes).
    std::function<std::vector<MeshSolution>(const Scene&, const Visibility&)> solve;
};

std::vector<StressSolver> stressSolvers() {
    HierarchicalOptions cheap;
    cheap.oracle = Oracle::BF;
    cheap.bfEpsilon = 1e-3;
    cheap.minAreaRelative = 1e-3;
    cheap.maxPasses = 2;
    cheap.shadowRays = 4;
    cheap.threads = 1;
    HierarchicalDMOptions dm;
    dm.hierarchy = cheap;
    dm.gatherRays = 8;
    dm.displayMesh.refineSize = 0.0;
    return {
        {"hierarchical",
         [cheap](const Scene& s, const Visibility& v) {
             return std::vector<MeshSolution>{solveHierarchical(s, v, cheap)};
         }},
        // The leaves and the final gather on the display mesh.
        {"hierarchical-dm",
         [dm](const Scene& s, const Visibility& v) {
             HierarchicalDMResult r = solveHierarchicalDM(s, v, dm);
             return std::vector<MeshSolution>{std::move(r.leaves), std::move(r.display)};
         }},
    };
}

void expectPhysicalRadiosity(const MeshSolution& sol, const std::string& what) {
    ASSERT_GT(sol.size(), 0u) << what;
    int bad = 0;
    for (std::size_t e = 0; e < sol.radiosity.size(); ++e)
        for (int c = 0; c < 3; ++c) {
            const double b = sol.radiosity[e][c];
            if ((!std::isfinite(b) || b < 0.0) && ++bad <= 3)
                ADD_FAILURE() << what << ": element " << e << " radiosity " << b;
        }
    for (std::size_t v = 0; v < sol.vertexRadiosity.size(); ++v)
        for (int c = 0; c < 3; ++c) {
            const double b = sol.vertexRadiosity[v][c];
            if ((!std::isfinite(b) || b < 0.0) && ++bad <= 6)
                ADD_FAILURE() << what << ": vertex " << v << " radiosity " << b;
        }
    EXPECT_EQ(bad, 0) << what;
}

TEST(DiscontinuityStress, GeneratedScenesMeshConformingAndSolvePhysically) {
    const std::vector<StressSolver> solvers = stressSolvers();
    setQuiet(true);
    std::int64_t segments = 0, triangles = 0;
    int scenes = 0;
    for (int i = 0; i < kScenes; ++i, ++scenes) {
        std::string description;
        const Scene scene = stressScene(i, description);
        SCOPED_TRACE(description);
        const DiscontinuitySet set = computeDiscontinuities(scene);
        const DisplayMesh mesh = buildDisplayMesh(scene, set);
        segments += set.segmentCount();
        triangles += mesh.stats.triangles;

        // The mesher welds points within 1e-7 of the diameter; where several
        // features meet within a few tolerances (shadow lines of two lights
        // converging at a box corner), welds chain and crossings of nearly
        // parallel constraints are rounded, so the mesh follows a segment
        // within a few tolerances: checked at ten.
        const double d = scene.diameter();
        expectConforming(scene, set, mesh, 1e-7 * d, true, 1e-12 * d, 1e-6 * d);
        double patchArea = 0.0, meshArea = 0.0;
        for (const Patch& p : scene.patches) patchArea += p.area;
        for (int t = 0; t < int(mesh.triangles.size()); ++t) meshArea += triangleArea(mesh, t);
        EXPECT_NEAR(meshArea, patchArea, 1e-9 * patchArea);

        const Visibility vis(scene);
        for (const StressSolver& s : solvers)
            for (const MeshSolution& m : s.solve(scene, vis)) expectPhysicalRadiosity(m, s.name);
        if (::testing::Test::HasFailure()) break;  // the first failing scene is enough to debug
    }
    setQuiet(false);
    std::printf("DM stress: %d scenes, %lld segments, %lld triangles\n", scenes,
                (long long)segments, (long long)triangles);
}

}  // namespace
}  // namespace hrad
