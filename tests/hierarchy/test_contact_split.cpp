// The contact split of the hierarchical method (HierarchicalOptions::
// contactSplit): the floor and a box's sides next to where the box stands,
// against path tracing, and the floor under the box left out of the solve.
#include <hrad/core/polygon.h>
#include <hrad/core/solution.h>
#include <hrad/core/visibility.h>
#include <hrad/hierarchy/hierarchical_solver.h>
#include <hrad/solvers/path_reference.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

using namespace hrad;
using namespace hrad::hierarchy;
using namespace hrad::solvers;

namespace {

void addQuad(Scene& s, Vec3 o, Vec3 u, Vec3 v, int material) {
    s.addPatch({o, o + u, o + u + v, o + v}, material);
}

// A closed unit room lit by a ceiling panel, with a box open at the bottom
// standing on the floor off the quadtree's lines: [x0, x1] x [0, h] x [z0, z1].
constexpr double x0 = 0.23, x1 = 0.51, z0 = 0.19, z1 = 0.47, h = 0.27;

Scene roomWithABox() {
    Scene s;
    s.materials.push_back(Material{"white", Color(0.7), Color(0.0)});
    s.materials.push_back(Material{"light", Color(0.0), Color(5.0)});
    s.materials.push_back(Material{"box", Color(0.5), Color(0.0)});
    const double a = 1.0, l0 = 0.4, l1 = 0.7;
    addQuad(s, {0, 0, 0}, {0, 0, a}, {a, 0, 0}, 0);  // floor, +y
    addQuad(s, {0, 0, 0}, {a, 0, 0}, {0, a, 0}, 0);
    addQuad(s, {0, 0, a}, {0, a, 0}, {a, 0, 0}, 0);
    addQuad(s, {0, 0, 0}, {0, a, 0}, {0, 0, a}, 0);
    addQuad(s, {a, 0, 0}, {0, 0, a}, {0, a, 0}, 0);
    addQuad(s, {0, a, 0}, {a, 0, 0}, {0, 0, l0}, 0);  // ceiling around the light
    addQuad(s, {0, a, l1}, {a, 0, 0}, {0, 0, a - l1}, 0);
    addQuad(s, {0, a, l0}, {l0, 0, 0}, {0, 0, l1 - l0}, 0);
    addQuad(s, {l1, a, l0}, {a - l1, 0, 0}, {0, 0, l1 - l0}, 0);
    addQuad(s, {l0, a, l0}, {l1 - l0, 0, 0}, {0, 0, l1 - l0}, 1);
    addQuad(s, {x0, h, z0}, {0, 0, z1 - z0}, {x1 - x0, 0, 0}, 2);  // top, +y
    addQuad(s, {x0, 0, z0}, {0, h, 0}, {x1 - x0, 0, 0}, 2);        // z = z0, -z
    addQuad(s, {x0, 0, z1}, {x1 - x0, 0, 0}, {0, h, 0}, 2);        // z = z1, +z
    addQuad(s, {x0, 0, z0}, {0, 0, z1 - z0}, {0, h, 0}, 2);        // x = x0, -x
    addQuad(s, {x1, 0, z0}, {0, h, 0}, {0, 0, z1 - z0}, 2);        // x = x1, +x
    return s;
}

/// Points a distance d from the box's foot: on the floor before each side
/// (normal +y) and on each side above the floor (its outward normal), three
/// along each side.
void contactPoints(double d, std::vector<SurfacePoint>& floor, std::vector<SurfacePoint>& sides) {
    for (double t : {0.25, 0.5, 0.75}) {
        const double x = x0 + t * (x1 - x0), z = z0 + t * (z1 - z0);
        floor.push_back({{x, 0, z0 - d}, {0, 1, 0}});
        floor.push_back({{x, 0, z1 + d}, {0, 1, 0}});
        floor.push_back({{x0 - d, 0, z}, {0, 1, 0}});
        floor.push_back({{x1 + d, 0, z}, {0, 1, 0}});
        sides.push_back({{x, d, z0}, {0, 0, -1}});
        sides.push_back({{x, d, z1}, {0, 0, 1}});
        sides.push_back({{x0, d, z}, {-1, 0, 0}});
        sides.push_back({{x1, d, z}, {1, 0, 0}});
    }
}

struct ContactErrors {
    double floor = 0.0, sides = 0.0;  ///< mean signed relative error (luminance), vertex values
};

ContactErrors contactErrors(const Scene& scene, const Visibility& vis) {
    std::vector<SurfacePoint> floor, sides;
    contactPoints(0.004, floor, sides);
    PathReferenceOptions po;
    po.minPaths = 8192;
    const std::vector<PointEstimate> rf = pathTraceRadiosity(scene, vis, floor, po);
    const std::vector<PointEstimate> rs = pathTraceRadiosity(scene, vis, sides, po);
    HierarchicalOptions o;
    o.boundsEpsilon = 1e-4;  // coarser than the default: seconds, not ten
    HierarchicalSolver solver(scene, vis, o);  // the contact split on, the default
    solver.run();
    const MeshSolution m = solver.meshSolution();
    const SolutionField field(scene, m);
    auto mean = [&](const std::vector<SurfacePoint>& pts, const std::vector<PointEstimate>& ref) {
        double sum = 0.0;
        for (std::size_t i = 0; i < pts.size(); ++i) {
            const int patch = findPatch(scene, pts[i].position, pts[i].normal);
            const double r = luminance(ref[i].radiosity);
            sum += luminance(field.smooth(patch, pts[i].position)) / r - 1.0;
        }
        return sum / double(pts.size());
    };
    return {mean(floor, rf), mean(sides, rs)};
}

/// Mean signed error of the vertex values over stratified points on every
/// non-emitting patch, sum (B - B_ref) / sum B_ref in luminance (issue 12's
/// bias), and the path reference's own standard error of that ratio.
struct Bias {
    double signedError = 0.0, standardError = 0.0;
};

Bias meanSignedError(const Scene& scene, const Visibility& vis, const HierarchicalOptions& o) {
    std::vector<SurfacePoint> pts;
    for (const SurfacePoint& x : samplePatchPoints(scene, 8, 7))
        if (!scene.material(scene.patches[x.patch]).isEmitter()) pts.push_back(x);
    PathReferenceOptions po;
    po.minPaths = 8192;
    const std::vector<PointEstimate> ref = pathTraceRadiosity(scene, vis, pts, po);
    HierarchicalSolver solver(scene, vis, o);
    solver.run();
    const MeshSolution m = solver.meshSolution();
    const SolutionField field(scene, m);
    double diff = 0.0, sum = 0.0, var = 0.0;
    for (std::size_t i = 0; i < pts.size(); ++i) {
        const double b = luminance(field.smooth(pts[i].patch, pts[i].position));
        diff += b - luminance(ref[i].radiosity);
        sum += luminance(ref[i].radiosity);
        const double se = luminance(ref[i].standardError);
        var += se * se;
    }
    return {diff / sum, std::sqrt(var) / sum};
}

}  // namespace

TEST(ContactSplit, FloorAndBoxSidesAtTheFootMatchPathTracing) {
    // 4 mm from where the box stands, the floor before each side and each
    // side above the floor, against path tracing (8192 paths a point, about
    // 1% standard error; the means of 12 points, 0.3%). Constant elements at
    // this epsilon are several percent off there (the floor's radiosity
    // changes fastest at the foot, and coarse partly visible links spread
    // light into the box's shadow along it), so 10%. Measured: floor +9.6%,
    // sides +5.5%. Without the split the floor elements reach under the box and
    // come out -47% (sides -13%); with the split but the hidden footprint
    // averaged into the vertices along its edge, the floor was -90%.
    const Scene scene = roomWithABox();
    const Visibility vis(scene);
    const ContactErrors e = contactErrors(scene, vis);
    std::printf("[ contact ] 4 mm from the foot, mean signed error of the vertex values: floor "
                "%+.2f%%, sides %+.2f%%\n",
                100 * e.floor, 100 * e.sides);
    EXPECT_LT(std::abs(e.floor), 0.10);
    EXPECT_LT(std::abs(e.sides), 0.10);
}

TEST(ContactSplit, TheFloorUnderTheBoxIsHiddenAndEnergyBalances) {
    // The split leaves the box's footprint as a leaf of its own, from which
    // every direction meets the inside of the box: it is hidden, with no
    // links and no radiosity, and the system still balances exactly.
    const Scene scene = roomWithABox();
    const Visibility vis(scene);
    HierarchicalOptions o;
    o.boundsEpsilon = 1e-4;
    o.contactSplit = true;
    HierarchicalSolver solver(scene, vis, o);
    solver.run();
    const nlohmann::json st = solver.stats();
    const double footprint = (x1 - x0) * (z1 - z0);
    EXPECT_EQ(st["hidden_elements"].get<int>(), 1);
    EXPECT_NEAR(st["hidden_area"].get<double>(), footprint, 1e-9 * footprint);
    const ElementTree& t = solver.elements();
    const LinkSet& L = solver.links();
    int hidden = 0;
    for (int e : t.leaves()) {
        const Vec3 c = t.centroid(e);
        if (t.patch(e) != 0 || c.x < x0 || c.x > x1 || c.z < z0 || c.z > z1) continue;
        ++hidden;
        for (int a = e; a >= 0; a = t.parent(a)) EXPECT_EQ(L.offset[a + 1], L.offset[a]) << a;
        EXPECT_EQ(solver.radiosity()[e], Color(0.0));
        // Under the box all along: no corner outside the footprint.
        for (const Vec3& p : t.polygon(e)) {
            EXPECT_GE(p.x, x0 - 1e-12);
            EXPECT_LE(p.x, x1 + 1e-12);
            EXPECT_GE(p.z, z0 - 1e-12);
            EXPECT_LE(p.z, z1 + 1e-12);
        }
    }
    EXPECT_EQ(hidden, 1);
    EXPECT_LT(st["energy_balance"]["relative_imbalance"].get<double>(), 1e-5);
}

TEST(ContactSplit, TheDefaultsHaveNoGlobalBias) {
    // Issue 12's bias, sum (B - B_ref) / sum B_ref of the vertex values over
    // 8 stratified points on each of the room's non-emitting patches,
    // against path tracing (8192 paths a point): within the 0.2% asked plus
    // three standard errors of the reference's sum (0.07%). Measured
    // against 4096 paths a point (0.11% standard error): +0.13% with the
    // split (the default), -0.55% without it, where floor elements reaching
    // under the box mix the floor under it with the lit floor around and
    // the box's sides gather that mean.
    const Scene scene = roomWithABox();
    const Visibility vis(scene);
    HierarchicalOptions o;
    o.boundsEpsilon = 1e-4;  // coarser than the default: seconds, not ten
    const Bias b = meanSignedError(scene, vis, o);
    std::printf("[ contact ] mean signed error of the vertex values %+.3f%%, reference "
                "standard error %.3f%%\n",
                100 * b.signedError, 100 * b.standardError);
    EXPECT_LT(std::abs(b.signedError), 0.002 + 3 * b.standardError);
}
