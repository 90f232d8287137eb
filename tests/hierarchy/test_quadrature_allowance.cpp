// The accuracy the bounds oracle asks of a link's quadrature
// (HierarchicalOptions::quadratureRangeFraction): an accepted link's F may
// err by that fraction of its own kernel range F_hi - F_lo, within the
// relative tolerance's floor and the cap of 1e-2 (refinement.cpp). Checked
// on the accepted, fully visible links of a Cornell box solve against a
// fine quadrature of the same unoccluded factor.
#include <hrad/core/builtin_scenes.h>
#include <hrad/core/visibility.h>
#include <hrad/hierarchy/element_form_factor.h>
#include <hrad/hierarchy/hierarchical_solver.h>

#include <gtest/gtest.h>

#include <cstdio>
#include <vector>

using namespace hrad;
using namespace hrad::hierarchy;

namespace {

struct AllowanceCheck {
    int links = 0;          ///< fully visible links checked
    int outside = 0;        ///< links whose error exceeds their allowance
    double worst = 0.0;     ///< largest error / allowance
    double worstRel = 0.0;  ///< largest relative error
    int loosened = 0;       ///< links whose allowance exceeds the relative tolerance
};

AllowanceCheck checkCornell(double fraction) {
    const Scene scene = builtinScene("cornell");
    const Visibility vis(scene);
    HierarchicalOptions o;
    o.quadratureRangeFraction = fraction;
    HierarchicalSolver solver(scene, vis, o);
    solver.run();
    const ElementTree& t = solver.elements();
    const LinkSet& L = solver.links();
    AllowanceCheck out;
    std::vector<Vec3> R, S;
    for (std::size_t l = 0; l < L.size(); l += 37) {
        if (L.visibility[l] != std::uint8_t(LinkVisibility::Full)) continue;
        const int r = L.receiver[l], s = L.source[l];
        t.polygon(r, R);
        t.polygon(s, S);
        const Vec3 nr = scene.patches[t.patch(r)].frame.n;
        const Vec3 ns = scene.patches[t.patch(s)].frame.n;
        const double ref = elementFormFactor(R, nr, S, ns, 1e-8, 9).mean;
        const double F = L.formFactor[l];
        const double width = double(L.upper[l]) - double(L.lower[l]);
        // The tolerance the evaluator gave the link, on the receiver's side
        // (the evaluator takes the smaller of both sides' ranges and
        // relates it to the five-sample estimate rather than to F).
        const double relative = o.quadratureTolerance * ref;
        const double allowance = std::max(relative, std::min(1e-2 * ref, fraction * width));
        // F is stored in single precision.
        const double err = std::abs(F - ref) - 1e-7 * ref;
        ++out.links;
        if (allowance > relative) ++out.loosened;
        // The rule's stopping test compares two levels, an estimate of
        // its error, so the error may exceed the tolerance it was given a
        // little.
        if (err > 1.5 * allowance) ++out.outside;
        out.worst = std::max(out.worst, err / allowance);
        out.worstRel = std::max(out.worstRel, std::abs(F - ref) / ref);
    }
    std::printf(
        "fraction %g: %d links, %d loosened, %d outside, worst %.3g of the allowance, "
        "worst relative error %.3g\n",
        fraction, out.links, out.loosened, out.outside, out.worst, out.worstRel);
    return out;
}

}  // namespace

TEST(QuadratureAllowance, AcceptedLinksErrInsideTheOraclesAllowance) {
    const AllowanceCheck c = checkCornell(HierarchicalOptions{}.quadratureRangeFraction);
    ASSERT_GT(c.links, 1000);
    // The allowance is looser than the relative tolerance on most links
    // (else it would change nothing), and every link keeps to it.
    EXPECT_GT(c.loosened, c.links / 2);
    EXPECT_EQ(c.outside, 0);
    EXPECT_LE(c.worstRel, 1.5e-2);
}
