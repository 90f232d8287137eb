// The far-field form of Lambert's factor (core/far_field.h) where the
// hierarchy uses it: the display gather's link factors stay within
// --far-field-tolerance of Lambert's exact factor, the form is taken at
// some of them and at none with the tolerance 0, and a solve with it on
// and off agrees within the tolerance.
#include <hrad/core/builtin_scenes.h>
#include <hrad/core/lambert_kernel.h>
#include <hrad/core/visibility.h>
#include <hrad/hierarchy/element_tree.h>
#include <hrad/hierarchy/hierarchical_solver.h>
#include <hrad/hierarchy/links.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

using namespace hrad;
using namespace hrad::hierarchy;

namespace {

/// Points of a grid over the floor of the Cornell box (patch `p`).
std::vector<Vec3> gridOver(const Scene& s, int p, int n) {
    const std::vector<Vec3>& v = s.patches[std::size_t(p)].vertices;
    std::vector<Vec3> xs;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
            const double a = (i + 0.5) / n, b = (j + 0.5) / n;
            xs.push_back((1 - a) * (1 - b) * v[0] + a * (1 - b) * v[1] + a * b * v[2] +
                         (1 - a) * b * v[3]);
        }
    return xs;
}

}  // namespace

TEST(FarFieldGather, CornellLinkFactorsWithinTheTolerance) {
    const Scene s = builtinScene("cornell");
    const Visibility vis(s);
    const int floor = 0;
    ASSERT_EQ(s.patches[floor].vertices.size(), 4u);
    for (const double tol : {0.0, 1e-4, 1e-2}) {
        HierarchicalOptions o;
        o.boundsEpsilon = 1e-4;  // a coarser hierarchy than the default, for time
        o.farFieldTolerance = tol;
        HierarchicalSolver solver(s, vis, o);
        solver.run();
        const ElementTree& t = solver.elements();
        const LinkSet& L = solver.links();
        const std::vector<Vec3> xs = gridOver(s, floor, 20);
        std::vector<std::size_t> row;
        const std::vector<double> F = solver.gatherFactors(floor, xs, row);
        const Vec3 n = s.patches[floor].normal();
        std::vector<Vec3> poly;
        int compared = 0, differing = 0;
        double worst = 0.0;
        for (std::size_t i = 0; i < xs.size(); ++i) {
            std::size_t k = row[i];
            for (int e = t.locate(floor, xs[i]); e >= 0; e = t.parent(e)) {
                if (e + 1 >= int(L.offset.size())) continue;
                for (std::uint32_t l = L.offset[e]; l < L.offset[e + 1]; ++l, ++k) {
                    if (std::isnan(F[k])) continue;
                    const int src = L.source[l];
                    t.polygon(src, poly);
                    const double exact = lambertFormFactor(
                        LambertSource(poly, s.patches[std::size_t(t.patch(src))].normal()), xs[i],
                        n);
                    ++compared;
                    if (F[k] != exact) ++differing;
                    const double rel = exact > 0.0 ? std::abs(F[k] - exact) / exact : F[k];
                    worst = std::max(worst, rel);
                    // The bound is relative to the exact factor; 1e-12 for
                    // the exact kernel's own rounding at a far source.
                    EXPECT_LE(std::abs(F[k] - exact), (tol + 1e-12) * exact)
                        << "tolerance " << tol << ", point " << i << ", link " << l;
                }
            }
            ASSERT_EQ(k, row[i + 1]);
        }
        std::printf("far-field tolerance %g: %d of %d link factors took the far field, worst "
                    "relative difference %.3g\n",
                    tol, differing, compared, worst);
        EXPECT_GT(compared, 2000);
        if (tol == 0.0) {
            EXPECT_EQ(differing, 0);
        } else {
            EXPECT_GT(differing, compared / 50);
        }
    }
}

TEST(FarFieldGather, CornellSolveAgreesWithItOff) {
    // The solve with the far field (in the link quadrature within a tenth
    // of the quadrature tolerance) against the solve without it: the same
    // hierarchy where no refinement decision sits within that margin, and
    // the gathered radiosity at points of the floor within the tolerance of
    // the quadrature where it is.
    const Scene s = builtinScene("cornell");
    const Visibility vis(s);
    HierarchicalOptions on, off;
    on.boundsEpsilon = off.boundsEpsilon = 1e-4;  // coarser than the default, for time
    on.farFieldTolerance = 1e-4;
    off.farFieldTolerance = 0.0;
    HierarchicalSolver a(s, vis, on), b(s, vis, off);
    a.run();
    b.run();
    const double rel = double(a.links().size()) / double(b.links().size()) - 1.0;
    EXPECT_LT(std::abs(rel), 0.01) << a.links().size() << " links against " << b.links().size();
    double sum = 0.0, ref = 0.0, worst = 0.0;
    for (const int p : {0, 1, 2, 3}) {
        for (const Vec3& x : gridOver(s, p, 12)) {
            std::uint64_t ra = 0, rb = 0;
            const double ga = luminance(a.gatherAt(p, x, false, 4, 7, ra));
            const double gb = luminance(b.gatherAt(p, x, false, 4, 7, rb));
            sum += (ga - gb) * (ga - gb);
            ref += gb * gb;
            worst = std::max(worst, std::abs(ga - gb) / std::max(gb, 1e-12));
        }
    }
    const double l2 = std::sqrt(sum / ref);
    std::printf("far field on against off: %zu and %zu links, relative L2 %.3g, worst %.3g\n",
                a.links().size(), b.links().size(), l2, worst);
    EXPECT_LT(l2, on.quadratureTolerance);
}
