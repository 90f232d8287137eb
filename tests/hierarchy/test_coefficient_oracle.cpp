// The coefficient oracle (oracles/coefficient_oracle.h): a Galerkin link's
// coupling against a higher-order estimate, weighted by the source's
// coefficients. It refines where that change is large (at a contact), its
// solution converges toward a finer one as epsilon falls, it is the same for
// any thread count, and it is refused where it does not apply.
#include <hrad/core/builtin_scenes.h>
#include <hrad/core/error.h>
#include <hrad/core/lagrange_field.h>
#include <hrad/core/visibility.h>
#include <hrad/hierarchy/hierarchical_solver.h>

#include <gtest/gtest.h>

#include "room_with_box.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

using namespace hrad;
using namespace hrad::hierarchy;
using hrad::test::addQuad;
using hrad::test::closedRoomWithBox;

namespace {

HierarchicalOptions coefficientOptions(double epsilon, ElementBasis basis = ElementBasis::Linear) {
    HierarchicalOptions o;
    o.oracle = Oracle::Coefficient;
    o.basis = basis;
    o.coefficientEpsilon = epsilon;
    o.minAreaRelative = 1e-5;
    return o;
}

/// The basis's field of a solve at an n x n grid of points on every patch.
std::vector<Color> sampledField(const Scene& scene, const HierarchicalSolver& solver, int n) {
    const LagrangeMesh mesh = solver.lagrangeMesh();
    const LagrangeField field(scene, mesh);
    std::vector<Color> out;
    for (int p = 0; p < int(scene.patches.size()); ++p) {
        const Patch& patch = scene.patches[std::size_t(p)];
        const std::vector<Vec3>& v = patch.vertices;
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j) {
                const double s = (i + 0.5) / n, t = (j + 0.5) / n;
                const Vec3 x = (1 - s) * (1 - t) * v[0] + s * (1 - t) * v[1] + s * t * v[2] +
                               (1 - s) * t * v[3];
                const std::optional<Color> b = field.radiosity(p, patch.frame.toLocal(x));
                out.push_back(b ? *b : Color(-1.0));
            }
    }
    return out;
}

/// Relative L2 difference of two sampled fields (luminance).
double relativeDifference(const std::vector<Color>& a, const std::vector<Color>& b) {
    double d = 0.0, s = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        const double x = luminance(a[i]), y = luminance(b[i]);
        d += (x - y) * (x - y);
        s += y * y;
    }
    return std::sqrt(d / s);
}

}  // namespace

TEST(CoefficientOracle, RefusedWithoutAGalerkinBasis) {
    const Scene scene = closedRoomWithBox();
    const Visibility vis(scene);
    HierarchicalOptions o = coefficientOptions(1e-4, ElementBasis::Constant);
    try {
        HierarchicalSolver solver(scene, vis, o);
        FAIL() << "the constant basis was accepted";
    } catch (const Error& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("--oracle coefficient"), std::string::npos) << what;
        EXPECT_NE(what.find("--basis"), std::string::npos) << what;
    }
    o = coefficientOptions(0.0);
    EXPECT_THROW(HierarchicalSolver(scene, vis, o), Error);
    // Another oracle with the constant basis is unaffected by the check.
    o = coefficientOptions(1e-4, ElementBasis::Constant);
    o.oracle = Oracle::Bounds;
    EXPECT_NO_THROW(HierarchicalSolver(scene, vis, o));
}

TEST(CoefficientOracle, RefinesTheFloorAtTheContact) {
    // A light panel stands on the floor. Next to its base the kernel between
    // the two varies without bound (they touch), so a linear block is far
    // from its higher-order estimate there (E_0 about F, where it is a few
    // percent of F a panel's height away); farther out the irradiance is
    // smooth and a linear field holds it on large elements.
    Scene s;
    s.materials.push_back(Material{"white", Color(0.5), Color(0.0)});
    s.materials.push_back(Material{"light", Color(0.0), Color(1.0)});
    addQuad(s, {0, 0, 0}, {0, 0, 1}, {1, 0, 0}, 0);          // floor y = 0, normal +y
    addQuad(s, {0.5, 0, 0.25}, {0, 0.3, 0}, {0, 0, 0.5}, 1);  // panel x = 0.5, normal +x
    ASSERT_GT(s.patches[1].frame.n.x, 0.0);
    const Visibility vis(s);
    HierarchicalSolver solver(s, vis, coefficientOptions(2e-4));
    solver.run();
    const ElementTree& t = solver.elements();
    double nearArea = 0.0, farArea = 0.0;
    int nearCount = 0, farCount = 0;
    for (int e : t.leaves()) {
        if (t.patch(e) != 0) continue;
        const Vec3 c = t.centroid(e);
        if (c.x < 0.5 || c.z < 0.25 || c.z > 0.75) continue;  // in front of the panel only
        double xmin = kInf;
        for (const Vec3& v : t.polygon(e)) xmin = std::min(xmin, v.x);
        if (xmin < 0.5 + 1e-9) {
            nearArea += t.area(e);
            ++nearCount;
        } else if (c.x > 0.8) {
            farArea += t.area(e);
            ++farCount;
        }
    }
    ASSERT_GT(nearCount, 0);
    ASSERT_GT(farCount, 0);
    const double nearMean = nearArea / nearCount, farMean = farArea / farCount;
    std::printf("[ coefficient ] floor leaves at the panel's base: %d, mean area %.3g; "
                "beyond x = 0.8: %d, %.3g\n",
                nearCount, nearMean, farCount, farMean);
    EXPECT_LT(nearMean, 0.25 * farMean);
}

TEST(CoefficientOracle, ConvergesTowardAFinerSolution) {
    const Scene scene = closedRoomWithBox();
    const Visibility vis(scene);
    auto solve = [&](double eps, std::size_t* leaves = nullptr) {
        HierarchicalSolver solver(scene, vis, coefficientOptions(eps));
        solver.run();
        if (leaves) *leaves = solver.elements().leaves().size();
        return sampledField(scene, solver, 12);
    };
    const std::vector<Color> fine = solve(2e-5);
    std::size_t n1 = 0, n2 = 0, n3 = 0;
    const double e1 = relativeDifference(solve(1.6e-3, &n1), fine);
    const double e2 = relativeDifference(solve(4e-4, &n2), fine);
    const double e3 = relativeDifference(solve(1e-4, &n3), fine);
    std::printf("[ coefficient ] against epsilon 2e-5: 1.6e-3 %.4f (%zu leaves), 4e-4 %.4f (%zu), "
                "1e-4 %.4f (%zu)\n",
                e1, n1, e2, n2, e3, n3);
    EXPECT_LT(n1, n2);
    EXPECT_LT(n2, n3);
    EXPECT_LT(e2, e1);
    EXPECT_LT(e3, e2);
}

TEST(CoefficientOracle, IdenticalForAnyThreadCount) {
    const Scene scene = closedRoomWithBox();
    const Visibility vis(scene);
    HierarchicalOptions o = coefficientOptions(2e-4, ElementBasis::Quadratic);
    o.threads = 1;
    HierarchicalSolver one(scene, vis, o);
    one.run();
    o.threads = 2;
    HierarchicalSolver two(scene, vis, o);
    two.run();
    ASSERT_EQ(one.elements().size(), two.elements().size());
    ASSERT_EQ(one.links().size(), two.links().size());
    for (int e = 0; e < one.elements().size(); ++e)
        ASSERT_EQ(one.radiosity()[e], two.radiosity()[e]) << e;
    const std::vector<Color> a = sampledField(scene, one, 6), b = sampledField(scene, two, 6);
    for (std::size_t i = 0; i < a.size(); ++i) ASSERT_EQ(a[i], b[i]) << i;
}

TEST(CoefficientOracle, FurnaceWithConservativeBounds) {
    // B = E / (1 - rho) everywhere: the mean is exact up to the links' form
    // factors summing to one, the transposed blocks balance the energy
    // exactly, and the conservative bounds, solved with --solve-bounds,
    // hold the exact answer on every leaf whatever the basis.
    const Color rho(0.5, 0.3, 0.8);
    const Scene scene = furnaceScene(1.0, rho, Color(1.0 / kPi));
    const Visibility vis(scene);
    HierarchicalOptions o = coefficientOptions(2e-4);
    o.minAreaRelative = 2e-4;
    o.alwaysSolveBounds = true;
    o.bounds = BoundVariant::Conservative;
    HierarchicalSolver solver(scene, vis, o);
    solver.run();
    ASSERT_TRUE(solver.hasBounds());
    const Color exact = Color(1.0) / (Color(1.0) - rho);
    const ElementTree& t = solver.elements();
    EXPECT_GT(t.size(), 6);
    Color mean(0.0);
    double area = 0.0;
    int outside = 0;
    for (int e : t.leaves()) {
        mean += t.area(e) * solver.radiosity()[e];
        area += t.area(e);
        for (int c = 0; c < 3; ++c)
            outside += solver.radiosityLower()[e][c] > exact[c] * (1 + 1e-5) ||
                       solver.radiosityUpper()[e][c] < exact[c] * (1 - 1e-5);
    }
    mean /= area;
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(mean[c], exact[c], 0.01 * exact[c]) << c;
    EXPECT_EQ(outside, 0);
    EXPECT_LT(solver.stats()["energy_balance"]["relative_imbalance"].get<double>(), 1e-5);
}

namespace {

/// Quantile q of v (sorted in place).
double quantile(std::vector<double>& v, double q) {
    std::sort(v.begin(), v.end());
    return v[std::size_t(q * double(v.size() - 1))];
}

}  // namespace

TEST(CoefficientOracle, EstimateTracksTheCouplingErrorOfSampledLinks) {
    // The oracle's E_j come from the receiver's (k+3)^2 rule against the
    // link's (k+1)^2 source cells. Against the link's own coupling error,
    // integrated at 8^2 receiver points and 4(k+1) x 4(k+1) source cells,
    // and weighed by the source's solved coefficients, the oracle's bound
    // E_0 |B| + max_j>0 E_j sum_j>0 |b_j| must track the error it stands
    // for, for every degree: if it grew with the number of coefficients,
    // its median ratio would rise with k; if it missed the error, its low
    // quantile would fall far below one. On the Cornell box the ratio's
    // 10%, 50% and 90% quantiles are 0.96 / 1.04 / 1.6 (linear), 0.97 /
    // 1.08 / 2.0 (quadratic), 0.85 / 1.07 / 2.0 (cubic).
    const Scene scene = closedRoomWithBox();
    const Visibility vis(scene);
    for (ElementBasis basis : {ElementBasis::Linear, ElementBasis::Quadratic, ElementBasis::Cubic}) {
        HierarchicalSolver solver(scene, vis, coefficientOptions(4e-4, basis));
        solver.run();
        const int k = int(basis);
        const LinkSet& L = solver.links();
        const ElementTree& t = solver.elements();
        std::vector<double> ratio;
        for (std::uint32_t l = 0; l < L.size(); l += 13) {
            if (t.kind(L.receiver[l]) == ElementTree::Kind::Cluster ||
                t.kind(L.source[l]) == ElementTree::Kind::Cluster || !(L.formFactor[l] > 0.f))
                continue;
            const CouplingResidual est = solver.couplingResidual(l, k + 3, k + 1);
            const CouplingResidual ref = solver.couplingResidual(l, 8, 4 * (k + 1));
            ASSERT_EQ(est.E.size(), std::size_t((k + 1) * (k + 1)));
            if (!(ref.weighted > 0.0)) continue;
            // The bounds hold what they bound, for any E_j.
            EXPECT_GE(ref.bound, ref.weighted * (1 - 1e-9));
            EXPECT_GE(ref.oracleBound, ref.bound * (1 - 1e-9));
            ratio.push_back(est.oracleBound / ref.weighted);
        }
        ASSERT_GE(ratio.size(), 20u);
        const double q10 = quantile(ratio, 0.1), q50 = quantile(ratio, 0.5),
                     q90 = quantile(ratio, 0.9);
        std::printf("[ coefficient ] degree %d, %zu links: oracle bound over the coupling error, "
                    "quantiles 10%% %.3f, 50%% %.3f, 90%% %.3f\n",
                    k, ratio.size(), q10, q50, q90);
        EXPECT_GT(q10, 0.5);
        EXPECT_GT(q50, 0.8);
        EXPECT_LT(q50, 2.0);
    }
}
