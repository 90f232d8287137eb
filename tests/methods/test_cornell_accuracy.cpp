// Accuracy on the Cornell box against a fine reference: convergence as the
// oracle's epsilon falls, and radiosity bounds that hold the reference.
//
// The reference is the uniform-mesh solution of solvers/ when this test
// executable links hrad::solvers (tests/CMakeLists.txt), else a hierarchical
// solution at a much smaller epsilon (converged well below the differences
// measured here). The metric is that of `hrad compare`: both solutions
// sampled flat at both meshes' element centroids, each point weighted by half
// its element's area, relative L2 over all surfaces and channels.
// solvers/adaptive.h has a PassCallback of its own.
#define HRAD_NO_HIERARCHY_PASS_CALLBACK_ALIAS
#include <hrad/core/builtin_scenes.h>
#include <hrad/core/polygon.h>
#include <hrad/core/solution.h>
#include <hrad/core/visibility.h>
#include <hrad/evaluation/error_metrics.h>
#include <hrad/hierarchy/hierarchical_method.h>
#include <hrad/hierarchy/hierarchical_solver.h>
#include <hrad/methods/hierarchical_dm.h>

#if __has_include(<hrad/solvers/uniform_method.h>)
#include <hrad/solvers/uniform_method.h>
#define HRAD_TEST_UNIFORM_REFERENCE 1
#else
#define HRAD_TEST_UNIFORM_REFERENCE 0
#endif

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>

using namespace hrad;
using namespace hrad::hierarchy;
using namespace hrad::evaluation;
using namespace hrad::solvers;
using namespace hrad::methods;

namespace {

struct Reference {
    Scene scene = builtinScene("cornell");
    std::unique_ptr<Visibility> vis = std::make_unique<Visibility>(scene);
    MeshSolution solution;
    std::unique_ptr<SolutionField> field;
    std::string kind;
};

const Reference& reference() {
    static const std::unique_ptr<Reference> ref = [] {
        auto r = std::make_unique<Reference>();
#if HRAD_TEST_UNIFORM_REFERENCE
        UniformMethodOptions u;
        u.mesh.elementsPerPatch = 0;
        u.mesh.maxEdge = 45.0;  // mm: about 3000 elements
        u.solver.tolerance = 1e-8;
        r->solution = solveUniform(r->scene, *r->vis, u);
        r->kind = "uniform, 45 mm";
#else
        HierarchicalOptions h;
        h.boundsEpsilon = 2e-6;
        h.shadowRays = 32;
        r->solution = solveHierarchical(r->scene, *r->vis, h);
        r->kind = "hierarchical, bounds epsilon 2e-6, 32 rays";
#endif
        r->field = std::make_unique<SolutionField>(r->scene, r->solution);
        std::printf("[ reference ] %s: %zu elements\n", r->kind.c_str(), r->solution.size());
        return r;
    }();
    return *ref;
}

/// Relative L2 difference as `hrad compare` computes it.
double compareL2(const Scene& scene, const MeshSolution& a, const MeshSolution& b) {
    const SolutionField fa(scene, a), fb(scene, b);
    double sq = 0.0, ref = 0.0;
    auto add = [&](const MeshSolution& m, const SolutionField& other, bool isRef) {
        for (std::size_t e = 0; e < m.size(); ++e) {
            const Vec3 c = polygonCentroid(m.polygon(e));
            const Color mine = m.radiosity[e], theirs = other.flat(m.patch[e], c);
            const Color r = isRef ? mine : theirs;
            const Color d = mine - theirs;
            sq += 0.5 * m.area[e] * glm::dot(d, d);
            ref += 0.5 * m.area[e] * glm::dot(r, r);
        }
    };
    add(a, fb, false);
    add(b, fa, true);
    return std::sqrt(sq / ref);
}

}  // namespace

TEST(CornellAccuracy, ConvergesAsEpsilonFalls) {
    const Reference& ref = reference();
    double previous = kInf;
    for (double eps : {2e-4, 5e-5, 1e-5}) {
        HierarchicalOptions o;
        o.boundsEpsilon = eps;
        // The solve's own leaf values: the final gather evaluates them at
        // the centroids, which the element averages of a uniform reference
        // at 45 mm do not resolve below about 0.7%.
        o.finalGather = false;
        const MeshSolution m = solveHierarchical(ref.scene, *ref.vis, o);
        const double l2 = compareL2(ref.scene, m, ref.solution);
        std::printf("[ cornell ] bounds epsilon %g: %zu leaves, %zu links, relative L2 %.4f\n", eps,
                    m.size(), m.stats["links"]["total"].get<std::size_t>(), l2);
        EXPECT_LT(l2, previous) << "epsilon " << eps;
        previous = l2;
    }
    EXPECT_LT(previous, 0.01);
}

TEST(CornellAccuracy, DefaultsAreUnderTwoPercent) {
    const Reference& ref = reference();
    const MeshSolution m = solveHierarchical(ref.scene, *ref.vis, HierarchicalOptions{});
    const double l2 = compareL2(ref.scene, m, ref.solution);
    std::printf("[ cornell ] defaults: relative L2 %.4f\n", l2);
    EXPECT_LT(l2, 0.02);
}

/// Points of tests/data/cornell_reference.csv (see tests/data/README.md).
struct PathReference {
    std::vector<Vec3> x;
    std::vector<int> patch;
    std::vector<Color> B;
};

PathReference readPathReference() {
    PathReference r;
    std::ifstream in(std::string(HRAD_TEST_DATA) + "/cornell_reference.csv");
    std::string line;
    std::getline(in, line);
    EXPECT_EQ(line.rfind("x,y,z,nx,ny,nz,patch_id,B_r,B_g,B_b", 0), 0u) << line;
    while (std::getline(in, line)) {
        std::stringstream ss(line);
        std::string cell;
        double v[10];
        for (double& d : v) {
            std::getline(ss, cell, ',');
            d = std::stod(cell);
        }
        r.x.emplace_back(v[0], v[1], v[2]);
        r.patch.push_back(int(v[6]));
        r.B.emplace_back(v[7], v[8], v[9]);
    }
    return r;
}

/// Relative L2 of luminance over the non-emitting points of the path
/// reference, as `hrad solve --reference` reports it: element values (cells)
/// and the vertex reconstruction.
std::pair<double, double> pathReferenceErrors(const Scene& scene, const MeshSolution& m) {
    const PathReference pts = readPathReference();
    EXPECT_EQ(pts.x.size(), 320u);
    const SolutionField field(scene, m);
    std::vector<Color> cell, vertex;
    std::vector<double> weight;
    for (std::size_t i = 0; i < pts.x.size(); ++i) {
        EXPECT_LT(std::size_t(pts.patch[i]), scene.patches.size());
        cell.push_back(field.flat(pts.patch[i], pts.x[i]));
        vertex.push_back(field.smooth(pts.patch[i], pts.x[i]));
        weight.push_back(scene.material(scene.patches[pts.patch[i]]).isEmitter() ? 0.0 : 1.0);
    }
    return {relativeErrors(cell, pts.B, weight).luminance.l2,
            relativeErrors(vertex, pts.B, weight).luminance.l2};
}

/// Mean signed error of the vertex reconstruction over the non-emitting
/// points of the path reference, sum (B - B_ref) / sum B_ref in luminance:
/// the global dark (or bright) bias of a solution (issue 12).
double pathReferenceBias(const Scene& scene, const MeshSolution& m) {
    const PathReference pts = readPathReference();
    const SolutionField field(scene, m);
    double diff = 0.0, sum = 0.0;
    for (std::size_t i = 0; i < pts.x.size(); ++i) {
        if (scene.material(scene.patches[pts.patch[i]]).isEmitter()) continue;
        diff += luminance(field.smooth(pts.patch[i], pts.x[i])) - luminance(pts.B[i]);
        sum += luminance(pts.B[i]);
    }
    return diff / sum;
}

TEST(CornellAccuracy, DefaultsAreUnderTwoPercentOfThePathReference) {
    // The reference's own error (about 0.2%) is small against the 2% asked
    // of the defaults. The scene alone: the uniform reference is not needed.
    const Scene scene = builtinScene("cornell");
    const Visibility vis(scene);
    const MeshSolution m = solveHierarchical(scene, vis, HierarchicalOptions{});
    const auto [lc, lv] = pathReferenceErrors(scene, m);
    const double bias = pathReferenceBias(scene, m);
    std::printf(
        "[ cornell ] defaults against the path reference: cells %.4f, vertices %.4f, mean "
        "signed error %.4f\n",
        lc, lv, bias);
    EXPECT_LT(lv, 0.02);
    // The vertex values follow the final gather's leaf means (-1.0% when
    // they kept the solve's), and the element trees are split along the
    // contact lines first (HierarchicalOptions::contactSplit): no floor
    // element mixes the floor under a block, or beside it in its shadow,
    // with the lit floor its sides see. The bias is then within the 0.2%
    // issue 12 asks (the reference's own standard error of this sum is
    // 0.016%); -0.62% without the split.
    EXPECT_NEAR(bias, 0.0, 0.002);
}

TEST(CornellAccuracy, DiscontinuityMeshDefaultsAreUnderOnePercentOfThePathReference) {
    // hierarchical-dm at its defaults, judged at its display mesh's vertex
    // values (the final gather), against the 1% asked of it.
    const Scene scene = builtinScene("cornell");
    const Visibility vis(scene);
    const HierarchicalDMResult r = solveHierarchicalDM(scene, vis, HierarchicalDMOptions{});
    const auto [lc, lv] = pathReferenceErrors(scene, r.display);
    std::printf(
        "[ cornell ] hierarchical-dm defaults against the path reference: cells %.4f, "
        "vertices %.4f\n",
        lc, lv);
    EXPECT_LT(lv, 0.01);
    // No global bias: within the 0.2% asked (the reference's own standard
    // error of this sum is 0.016%). A final gather that takes every source
    // at its mean radiosity is 0.36% too dark here.
    const double bias = pathReferenceBias(scene, r.display);
    std::printf("[ cornell ] hierarchical-dm mean signed error %.4f\n", bias);
    EXPECT_NEAR(bias, 0.0, 0.002);
}

TEST(CornellAccuracy, DiscontinuityMeshCellsFromAgreeingVerticesKeepTheirError) {
    // A display triangle whose vertices' direct light agrees takes their
    // mean instead of a gather at its centroid (--dm-cell-tolerance): most
    // of the box's triangles lie in full light or full shadow, where the
    // direct field is smooth, and the cells keep the error of gathering at
    // every centroid against the path reference (within its noise, and far
    // from what a cell mixing lit and shadowed corners would cost).
    const Scene scene = builtinScene("cornell");
    const Visibility vis(scene);
    HierarchicalDMOptions every;
    every.cellTolerance = 0.0;
    HierarchicalDMOptions agreeing;
    agreeing.cellTolerance = 0.05;
    const HierarchicalDMResult a = solveHierarchicalDM(scene, vis, every);
    const HierarchicalDMResult b = solveHierarchicalDM(scene, vis, agreeing);
    const auto [ca, va] = pathReferenceErrors(scene, a.display);
    const auto [cb, vb] = pathReferenceErrors(scene, b.display);
    const auto& fb = b.display.stats["final_gather"];
    const double interpolated = fb["cells_interpolated"].get<double>();
    const double gathered = fb["cells_gathered"].get<double>();
    std::printf(
        "[ cornell ] cells from agreeing vertices: %.0f interpolated, %.0f gathered; cells "
        "%.4f (every centroid %.4f), vertices %.4f (%.4f)\n",
        interpolated, gathered, cb, ca, vb, va);
    EXPECT_EQ(a.display.stats["final_gather"]["cells_interpolated"].get<double>(), 0.0);
    EXPECT_GT(interpolated, gathered);
    EXPECT_GT(gathered, 0.0);  // the penumbrae are gathered
    // The vertices are the same gather.
    EXPECT_EQ(va, vb);
    EXPECT_LT(cb, ca + 0.0005);
}

TEST(CornellAccuracy, DiscontinuityMeshWithALinearBasisIsUnderHalfAPercent) {
    // The linear Galerkin basis on the discontinuity mesh's elements
    // (triangles, quads and the convex polygons its line splits leave; issue
    // 12's target 0.5%), with its first moments in the final gather's
    // source term, so the bias stays within the 0.2% asked.
    const Scene scene = builtinScene("cornell");
    const Visibility vis(scene);
    HierarchicalDMOptions o;
    o.hierarchy.basis = ElementBasis::Linear;
    const HierarchicalDMResult r = solveHierarchicalDM(scene, vis, o);
    const auto [lc, lv] = pathReferenceErrors(scene, r.display);
    const double bias = pathReferenceBias(scene, r.display);
    std::printf(
        "[ cornell ] hierarchical-dm, linear basis: cells %.4f, vertices %.4f, mean signed "
        "error %.4f\n",
        lc, lv, bias);
    EXPECT_LT(lv, 0.005);
    EXPECT_NEAR(bias, 0.0, 0.002);
    EXPECT_LT(r.leaves.stats["energy_balance"]["relative_imbalance"].get<double>(), 1e-5);
}

TEST(CornellAccuracy, HierarchicalWithALinearBasisIsUnbiased) {
    // The linear Galerkin basis of --method hierarchical at its defaults
    // (the contact split on; DefaultsAreUnderTwoPercentOfThePathReference):
    // no global bias beyond the 0.2% issue 12 asks (-0.39% with floor
    // elements across the blocks' contacts).
    const Scene scene = builtinScene("cornell");
    const Visibility vis(scene);
    HierarchicalOptions o;
    o.basis = ElementBasis::Linear;
    const MeshSolution m = solveHierarchical(scene, vis, o);
    const auto [lc, lv] = pathReferenceErrors(scene, m);
    const double bias = pathReferenceBias(scene, m);
    std::printf(
        "[ cornell ] hierarchical, linear basis: cells %.4f, vertices %.4f, mean signed error "
        "%.4f\n",
        lc, lv, bias);
    EXPECT_LT(lv, 0.012);
    EXPECT_NEAR(bias, 0.0, 0.002);
}

namespace {

/// Issue 12's targets for a basis of degree 2 or 3: vertex error under 1%
/// against the path reference, mean signed error within 0.2%.
void expectUnderOnePercentAndUnbiased(const Scene& scene, const MeshSolution& m,
                                      const char* method, ElementBasis basis) {
    const auto [lc, lv] = pathReferenceErrors(scene, m);
    const double bias = pathReferenceBias(scene, m);
    std::printf(
        "[ cornell ] %s, basis of degree %d: cells %.4f, vertices %.4f, mean signed error "
        "%.4f\n",
        method, int(basis), lc, lv, bias);
    EXPECT_LT(lv, 0.01) << method << " " << int(basis);
    EXPECT_NEAR(bias, 0.0, 0.002) << method << " " << int(basis);
}

}  // namespace

TEST(CornellAccuracy, HierarchicalWithHigherOrderBasesIsUnderOnePercentAndUnbiased) {
    // Issue 12's 1% for the cubic basis of --method hierarchical at its
    // defaults, and the quadratic one beside it; both without a global bias
    // beyond the 0.2% asked. The vertex values are the basis's field at the
    // element corners, averaged where elements meet (0.69% and 0.72% here;
    // the reference's own noise is about 0.2%), so a coarser field would
    // show here as a darker, less accurate display.
    const Scene scene = builtinScene("cornell");
    const Visibility vis(scene);
    for (const ElementBasis basis : {ElementBasis::Quadratic, ElementBasis::Cubic}) {
        HierarchicalOptions o;
        o.basis = basis;
        expectUnderOnePercentAndUnbiased(scene, solveHierarchical(scene, vis, o), "hierarchical",
                                         basis);
    }
}

TEST(CornellAccuracy, DiscontinuityMeshWithHigherOrderBasesIsUnbiased) {
    // hierarchical-dm with the quadratic and cubic bases: the final gather
    // takes each fully visible source's first moments from its coefficients,
    // so neither shows a global bias beyond the 0.2% asked, and both stay
    // within the 1% asked of the default method.
    const Scene scene = builtinScene("cornell");
    const Visibility vis(scene);
    for (const ElementBasis basis : {ElementBasis::Quadratic, ElementBasis::Cubic}) {
        HierarchicalDMOptions o;
        o.hierarchy.basis = basis;
        expectUnderOnePercentAndUnbiased(scene, solveHierarchicalDM(scene, vis, o).display,
                                         "hierarchical-dm", basis);
    }
}

TEST(CornellAccuracy, CoefficientOracleWithALinearBasisIsUnderTwoPercent) {
    // The coefficient oracle re-weighs each kept link's coupling errors by
    // the current solution in every pass; at pass 0 only the emitters have
    // radiosity, so an oracle that lost the errors between passes (6.6%
    // here) refines for direct light alone. Issue 12's 2% for the linear
    // basis, at the oracle's default epsilon and at 8e-5, the setting that
    // reaches it in about a fifth of the constant default's time (figure 14).
    const Scene scene = builtinScene("cornell");
    const Visibility vis(scene);
    for (const double epsilon : {2e-5, 8e-5}) {
        HierarchicalOptions o;
        o.basis = ElementBasis::Linear;
        o.oracle = Oracle::Coefficient;
        o.coefficientEpsilon = epsilon;
        const MeshSolution m = solveHierarchical(scene, vis, o);
        const auto [lc, lv] = pathReferenceErrors(scene, m);
        std::printf(
            "[ cornell ] coefficient oracle at %g, linear basis: cells %.4f, vertices %.4f\n",
            epsilon, lc, lv);
        EXPECT_LT(lv, 0.02) << epsilon;
    }
}

namespace {

bool insideBounds(Color r, Color lo, Color hi) {
    bool in = true;
    for (int c = 0; c < 3; ++c)
        in = in && r[c] >= lo[c] - 1e-9 * (1 + r[c]) && r[c] <= hi[c] + 1e-9 * (1 + r[c]);
    return in;
}

/// Share of leaves whose [B_lo, B_hi] holds the fine uniform solution at
/// their centroid, and share of the path reference's points inside the
/// bounds of the leaf they lie in.
std::pair<double, double> boundsHoldTheReferences(BoundVariant variant) {
    const Reference& ref = reference();
    HierarchicalOptions o;
    o.bounds = variant;
    HierarchicalSolver s(ref.scene, *ref.vis, o);
    s.run();
    EXPECT_TRUE(s.hasBounds());
    const ElementTree& t = s.elements();
    int inside = 0, total = 0;
    for (int e : t.leaves()) {
        inside += insideBounds(ref.field->flat(t.patch(e), t.centroid(e)), s.radiosityLower()[e],
                               s.radiosityUpper()[e]);
        ++total;
    }
    // Area-weighted relative width of the bounds (luminance-free: summed channels).
    double width = 0.0, mass = 0.0;
    for (int e : t.leaves()) {
        const Color d = s.radiosityUpper()[e] - s.radiosityLower()[e], b = s.radiosity()[e];
        width += t.area(e) * (d.x + d.y + d.z);
        mass += t.area(e) * (b.x + b.y + b.z);
    }
    std::printf("[ cornell ] %s bounds: relative width %.3f\n",
                std::string(toString(variant)).c_str(), width / mass);
    const PathReference pts = readPathReference();
    int pin = 0;
    for (std::size_t i = 0; i < pts.x.size(); ++i) {
        const int e = t.locate(pts.patch[i], pts.x[i]);
        pin += insideBounds(pts.B[i], s.radiosityLower()[e], s.radiosityUpper()[e]);
    }
    const nlohmann::json st = s.stats();
    std::printf(
        "[ cornell ] %s bounds: %zu leaves, %zu links, %.2f s refine + %.2f s solve; uniform "
        "reference inside [B_lo, B_hi] at %d of %d leaves (%.1f%%), path reference at %d of %zu "
        "points\n",
        std::string(toString(variant)).c_str(), t.leaves().size(), s.links().size(),
        st["time"]["refine_seconds"].get<double>(), st["time"]["solve_seconds"].get<double>(),
        inside, total, 100.0 * inside / total, pin, pts.x.size());
    return {double(inside) / double(total), double(pin) / double(pts.x.size())};
}

}  // namespace

TEST(CornellAccuracy, BoundsHoldTheReference) {
    const auto [leaves, points] = boundsHoldTheReferences(BoundVariant::Estimated);
    EXPECT_GE(leaves, 0.95);
}

TEST(CornellAccuracy, ConservativeBoundsHoldTheReferences) {
    // The conservative ranges prove B_lo <= B <= B_hi for the exact solution;
    // the references carry their own (small) errors. These bounds are wide
    // (the printed relative width): touching elements keep F_hi = 1.
    const auto [leaves, points] = boundsHoldTheReferences(BoundVariant::Conservative);
    EXPECT_GE(leaves, 0.95);
    EXPECT_GE(points, 0.95);
}
