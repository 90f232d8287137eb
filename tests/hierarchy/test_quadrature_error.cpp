// The link quadrature's error estimate against its actual error, on links
// sampled from hierarchical solves of the Cornell box and the furnished
// room. The reference is an independent adaptive integral of Lambert's
// point factor: the receiver cut into triangles, each integrated by the
// degree-5 seven-point rule of Radon (1948) on three uniform levels and then
// adaptively to 1e-9 of the link's factor.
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

struct Check {
    int links = 0, outside = 0;
    double worst = 0.0;     ///< largest actual error / estimate
    double worstRel = 0.0;  ///< largest relative error
    double meanRel = 0.0;   ///< mean relative error
    double meanEvals = 0.0;
};

/// The links of a hierarchical solve at the defaults: every stride-th
/// element-to-element link, its smaller element as the receiver (as the
/// hierarchy integrates it).
struct SampledLinks {
    std::vector<std::vector<Vec3>> R, S;
    std::vector<Vec3> nr, ns;
};

SampledLinks sampleLinks(const Scene& scene, int stride) {
    const Visibility vis(scene);
    HierarchicalOptions o;
    HierarchicalSolver solver(scene, vis, o);
    solver.run();
    const ElementTree& t = solver.elements();
    const LinkSet& L = solver.links();
    SampledLinks out;
    for (std::size_t l = 0; l < L.size(); l += std::size_t(stride)) {
        int r = L.receiver[l], s = L.source[l];
        if (t.patch(r) < 0 || t.patch(s) < 0) continue;  // cluster links
        if (t.area(s) < t.area(r)) std::swap(r, s);
        out.R.push_back(t.polygon(r));
        out.S.push_back(t.polygon(s));
        out.nr.push_back(scene.patches[t.patch(r)].frame.n);
        out.ns.push_back(scene.patches[t.patch(s)].frame.n);
    }
    return out;
}

Check check(const SampledLinks& g, double tol) {
    Check out;
    for (std::size_t l = 0; l < g.R.size(); ++l) {
        const ElementFormFactor f = elementFormFactor(g.R[l], g.nr[l], g.S[l], g.ns[l], tol, 6);
        const double ref = reference(g.R[l], g.nr[l], g.S[l], g.ns[l], std::max(f.mean, 1e-300));
        const double err = std::abs(f.mean - ref);
        // The reference's own error, and rounding.
        const double allowed = f.error + 1e-9 * ref;
        ++out.links;
        out.meanEvals += f.evaluations;
        if (err > allowed) {
            ++out.outside;
            std::printf("link %zu: F %.7g, reference %.7g, error %.3g, estimate %.3g, %d "
                        "evaluations\n",
                        l, f.mean, ref, err, f.error, f.evaluations);
        }
        out.worst = std::max(out.worst, err / allowed);
        if (ref > 0.0) {
            out.worstRel = std::max(out.worstRel, err / ref);
            out.meanRel += err / ref;
        }
    }
    out.meanEvals /= std::max(out.links, 1);
    out.meanRel /= std::max(out.links, 1);
    std::printf("tolerance %g: %d links, %d outside their estimate, worst %.3g of it; relative "
                "error mean %.3g, worst %.3g; %.1f evaluations\n",
                tol, out.links, out.outside, out.worst, out.meanRel, out.worstRel, out.meanEvals);
    return out;
}

void checkScene(const Scene& scene, int stride) {
    const SampledLinks g = sampleLinks(scene, stride);
    ASSERT_GT(g.R.size(), 1000u);
    for (double tol : {1e-4, 1e-3}) {
        const Check c = check(g, tol);
        EXPECT_EQ(c.outside, 0) << "tolerance " << tol;
    }
}

}  // namespace

TEST(QuadratureError, CornellLinksErrWithinTheirEstimate) {
    checkScene(builtinScene("cornell"), 97);
}

TEST(QuadratureError, FurnishedRoomLinksErrWithinTheirEstimate) {
    checkScene(loadSceneSource(std::string(HRAD_SCENES) + "/furnished_room.toml").scene, 211);
}

TEST(QuadratureError, SourceCornerOnTheReceiversEdgeIsWithinTheEstimate) {
    // A wall piece standing on the receiver's edge from a fraction `a` of
    // its length on, as element boundaries of two patches fall when one is
    // split along contact lines: F(x) jumps at the source's corner (towards
    // 1/2 along the shared part of the edge, smooth and smaller beyond it),
    // and two levels of the cell holding it can agree by chance. The
    // receiver is 3.7 times longer than wide, as on the furnished room's
    // ceiling where a sampled link (a = 0.2) erred 1.8 times its estimate.
    const double w = 0.27, h = 0.68;
    const std::vector<Vec3> r = {{0, 0, 0}, {1, 0, 0}, {1, w, 0}, {0, w, 0}};
    int links = 0;
    for (double a : {0.1, 0.2, 0.3, 1.0 / 3.0, 0.45, 0.7, 0.9}) {
        const std::vector<Vec3> s = {{a, w, 0}, {1, w, 0}, {1, w, h}, {a, w, h}};
        for (double tol : {1e-4, 1e-3}) {
            const ElementFormFactor f = elementFormFactor(r, {0, 0, 1}, s, {0, -1, 0}, tol, 6);
            const double ref = reference(r, {0, 0, 1}, s, {0, -1, 0}, f.mean);
            EXPECT_LE(std::abs(f.mean - ref), f.error + 1e-9 * ref)
                << "corner at " << a << ", tolerance " << tol << ": F " << f.mean
                << ", reference " << ref << ", estimate " << f.error;
            ++links;
        }
    }
    EXPECT_EQ(links, 14);
}

TEST(QuadratureError, SourcePlaneCrossingTheReceiverIsWithinTheEstimate) {
    // A wall piece above the floor whose plane crosses the receiver: the
    // one-sided F(x) is 0 behind that plane and grows linearly in front of
    // it, a kink along the line where the plane meets the receiver, which
    // two levels of the cells it crosses need not see. As on the furnished
    // room, where a link from a triangle of the floor to such a wall piece
    // erred 2.8 times its estimate at tolerance 1e-3.
    const std::vector<std::vector<Vec3>> receivers = {
        {{0, 0, 0}, {1, 0, 0}, {0.3, 0.8, 0}},
        {{0, 0, 0}, {1, 0, 0}, {1, 0.6, 0}, {0, 0.6, 0}}};
    int links = 0, worse = 0;
    for (const auto& r : receivers)
        for (double a : {0.13, 0.27, 0.4, 0.52, 0.61, 0.77, 0.9})
            for (double z0 : {0.02, 0.1, 0.3}) {
                const std::vector<Vec3> s = {
                    {a, -0.2, z0}, {a, 1.0, z0}, {a, 1.0, z0 + 0.4}, {a, -0.2, z0 + 0.4}};
                for (double tol : {1e-4, 1e-3}) {
                    const ElementFormFactor f =
                        elementFormFactor(r, {0, 0, 1}, s, {1, 0, 0}, tol, 6);
                    const double ref = reference(r, {0, 0, 1}, s, {1, 0, 0}, f.mean);
                    const double err = std::abs(f.mean - ref);
                    EXPECT_LE(err, f.error + 1e-9 * ref)
                        << r.size() << "-gon, plane at x = " << a << ", source from z = " << z0
                        << ", tolerance " << tol << ": F " << f.mean << ", reference " << ref
                        << ", estimate " << f.error;
                    if (err > tol * ref) ++worse;
                    ++links;
                }
            }
    EXPECT_EQ(links, 84);
    // Within the tolerance too, not only within an estimate above it
    // (integrated across the line, 16 of them were not).
    EXPECT_EQ(worse, 0);
    // Two receivers from a random scan, a triangle and a parallelogram of
    // the floor crossed by a vertical wall piece's plane: integrated across
    // the line, they erred 3.9 and 15.9 times their estimates.
    struct Case {
        std::vector<Vec3> r, s;
        Vec3 ns;
        double tol;
    };
    const Case cases[] = {
        {{{0.775830, 0.219181, 0}, {0.764059, 0.774720, 0}, {0.367864, 0.915039, 0}},
         {{0.331804, 0.514007, 0.061752},
          {0.607443, 0.814374, 0.061752},
          {0.607443, 0.814374, 0.257416},
          {0.331804, 0.514007, 0.257416}},
         {0.736784, -0.676128, 0},
         1e-3},
        {{{0.178221, 0.312582, 0},
          {0.572765, 0.097543, 0},
          {0.955576, 0.322537, 0},
          {0.561032, 0.537576, 0}},
         {{0.200357, -0.384398, 0.294138},
          {0.393128, 0.823345, 0.294138},
          {0.393128, 0.823345, 0.620408},
          {0.200357, -0.384398, 0.620408}},
         {0.987500, -0.157617, 0},
         1e-4}};
    for (const Case& c : cases) {
        const Vec3 ns = glm::normalize(c.ns);
        const ElementFormFactor f = elementFormFactor(c.r, {0, 0, 1}, c.s, ns, c.tol, 6);
        const double ref = reference(c.r, {0, 0, 1}, c.s, ns, f.mean);
        EXPECT_LE(std::abs(f.mean - ref), f.error + 1e-9 * ref)
            << c.r.size() << "-gon, tolerance " << c.tol << ": F " << f.mean << ", reference "
            << ref << ", estimate " << f.error;
    }
}

TEST(QuadratureError, ThinReceiverInContactWithTheSourceIsWithinTheEstimate) {
    // A chair leg's face, a strip w wide and 0.21 high, standing on the
    // floor, and a triangle of the floor with its right angle at the foot
    // of the strip: one leg (L) along the strip's bottom edge, past its
    // end, the other (D) straight out in front of it. F(x) tends to 1/2
    // along the shared edge and changes on the scale of the strip's width
    // near its foot. As on the furnished room (w = 0.0175, L = 0.31,
    // D = 0.0946), where such a link erred 7 times its estimate, and
    // 9.7 times the tolerance: split into similar quarters, a long strip
    // stays one at every level, and two levels of it agree by chance.
    // Within the tolerance too where no cell was left above its share.
    int links = 0;
    for (double w : {0.005, 0.0175, 0.05})
        for (double L : {0.1, 0.31})
            for (double D : {0.0946, 0.3}) {
                const double H = 0.21;
                // Counter-clockwise about +y: the strip faces the triangle.
                const std::vector<Vec3> r = {{0, 0, 0}, {0, 0, H}, {w, 0, H}, {w, 0, 0}};
                const std::vector<Vec3> s = {{0, 0, 0}, {L, 0, 0}, {0, D, 0}};
                for (double tol : {1e-4, 1e-3}) {
                    const ElementFormFactor f = elementFormFactor(r, {0, 1, 0}, s, {0, 0, 1}, tol, 6);
                    const double ref = reference(r, {0, 1, 0}, s, {0, 0, 1}, f.mean);
                    const double err = std::abs(f.mean - ref);
                    EXPECT_LE(err, f.error + 1e-9 * ref)
                        << "w " << w << ", L " << L << ", D " << D << ", tolerance " << tol
                        << ": F " << f.mean << ", reference " << ref << ", estimate " << f.error;
                    if (f.unmetError <= tol * f.mean) {
                        EXPECT_LE(err, tol * ref + 1e-9 * ref)
                            << "w " << w << ", L " << L << ", D " << D << ", tolerance " << tol
                            << ": F " << f.mean << ", reference " << ref << ", estimate "
                            << f.error << ", unmet " << f.unmetError;
                    }
                    ++links;
                }
            }
    EXPECT_EQ(links, 24);
}
