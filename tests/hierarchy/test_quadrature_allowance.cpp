// The accuracy a solve's accepted links have: the form factor of every
// sampled, fully visible element link of a default hierarchical solve,
// against a converged quadrature of the same unoccluded factor
// (quadrature_reference.h), errs by at most the link's allowance, the
// relative quadrature tolerance times F. A link whose quadrature cannot meet
// it within its depth (a contact: the kernel's log singularity along the
// shared edge) is integrated deeper (refinement.cpp); one still over it at
// the deepest is refined where that error matters at the oracle's tolerance
// and kept otherwise. A kept link must be one the deepest quadrature leaves
// over its allowance, its error within that quadrature's estimate, and such
// links must be rare.
#include <hrad/core/builtin_scenes.h>
#include <hrad/core/scene_file.h>
#include <hrad/core/visibility.h>
#include <hrad/hierarchy/element_form_factor.h>
#include <hrad/hierarchy/hierarchical_solver.h>

#include <gtest/gtest.h>

#include "quadrature_reference.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

using namespace hrad;
using namespace hrad::hierarchy;
using hrad::test::reference;

namespace {

struct AllowanceCheck {
    int links = 0;          ///< fully visible element links checked
    int outside = 0;        ///< links whose error exceeds their allowance, not kept
    int kept = 0;           ///< over their allowance where the depth left them so
    double worst = 0.0;     ///< largest error / allowance
    double worstRel = 0.0;  ///< largest relative error
};

AllowanceCheck checkLinks(const Scene& scene, int stride) {
    const Visibility vis(scene);
    const HierarchicalOptions o;
    HierarchicalSolver solver(scene, vis, o);
    solver.run();
    const ElementTree& t = solver.elements();
    const LinkSet& L = solver.links();
    AllowanceCheck out;
    std::vector<Vec3> R, S;
    for (std::size_t l = 0; l < L.size(); l += std::size_t(stride)) {
        if (L.visibility[l] != std::uint8_t(LinkVisibility::Full)) continue;
        int r = L.receiver[l], s = L.source[l];
        if (t.patch(r) < 0 || t.patch(s) < 0) continue;  // cluster links
        const double F = L.formFactor[l];
        // The reference over the smaller element, as the hierarchy
        // integrates it; the relative error is the same both ways.
        double scale = 1.0;
        if (t.area(s) < t.area(r)) {
            std::swap(r, s);
            scale = t.area(r) / t.area(s);
        }
        t.polygon(r, R);
        t.polygon(s, S);
        const Vec3 nr = scene.patches[t.patch(r)].frame.n;
        const Vec3 ns = scene.patches[t.patch(s)].frame.n;
        const double ref = scale * reference(R, nr, S, ns, std::max(F / scale, 1e-300));
        if (!(ref > 0.0)) continue;
        // The tolerance bounds the estimate relative to the link's own F;
        // F is stored in single precision.
        const double allowance = o.quadratureTolerance * ref + 1e-7 * ref;
        const double err = std::abs(F - ref);
        ++out.links;
        if (err > allowance) {
            const ElementFormFactor f =
                elementFormFactor(R, nr, S, ns, o.quadratureTolerance, o.quadratureDepth);
            // At the deepest quadrature the refinement tries (refinement.cpp).
            const ElementFormFactor g = elementFormFactor(R, nr, S, ns, o.quadratureTolerance,
                                                          std::max(12, o.quadratureDepth));
            // Kept over its allowance: the depth left the estimate above it,
            // and the estimate bounds the error.
            const bool kept = g.unmetError > o.quadratureTolerance * g.mean &&
                              err / scale <= g.error + 1e-7 * ref / scale;
            (kept ? out.kept : out.outside) += 1;
            std::printf("%s: link %zu, patches %d -> %d (levels %d, %d), F %.7g, reference "
                        "%.7g, error %.3g of F; at the default depth the estimate is %.3g of F, "
                        "%.3g of it unmet; at 12 levels %.3g, %.3g unmet\n",
                        kept ? "kept" : "outside", l, t.patch(L.receiver[l]),
                        t.patch(L.source[l]), t.level(L.receiver[l]), t.level(L.source[l]), F,
                        ref, err / ref, f.error / f.mean, f.unmetError / f.mean,
                        g.error / g.mean, g.unmetError / g.mean);
            continue;
        }
        out.worst = std::max(out.worst, err / allowance);
        out.worstRel = std::max(out.worstRel, err / ref);
    }
    std::printf("%d links, %d outside their allowance, %d kept over it, worst of the others "
                "%.3g of it, worst relative error %.3g\n",
                out.links, out.outside, out.kept, out.worst, out.worstRel);
    return out;
}

}  // namespace

TEST(QuadratureAllowance, CornellLinksErrWithinTheirAllowance) {
    const AllowanceCheck c = checkLinks(builtinScene("cornell"), 37);
    ASSERT_GT(c.links, 1000);
    EXPECT_EQ(c.outside, 0);
    EXPECT_LE(c.kept * 100, c.links);
}

TEST(QuadratureAllowance, FurnishedRoomLinksErrWithinTheirAllowance) {
    const AllowanceCheck c = checkLinks(
        loadSceneSource(std::string(HRAD_SCENES) + "/furnished_room.toml").scene, 101);
    ASSERT_GT(c.links, 1000);
    EXPECT_EQ(c.outside, 0);
    EXPECT_LE(c.kept * 100, c.links);
}
