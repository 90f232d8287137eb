// The final gather's folded fields (hierarchy/folded_gather.h): at many
// points of real scenes each field stays within its a priori bound of the
// exact sum of the links it stands for, links do fold, and with the
// tolerance 0 nothing folds and the gather is the unfolded one bit for bit.
#include <hrad/core/builtin_scenes.h>
#include <hrad/core/sampling.h>
#include <hrad/core/visibility.h>
#include <hrad/hierarchy/element_tree.h>
#include <hrad/hierarchy/folded_gather.h>
#include <hrad/hierarchy/hierarchical_solver.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

using namespace hrad;
using namespace hrad::hierarchy;

namespace {

/// A point of convex element e: a random convex combination of its fan.
Vec3 pointIn(const ElementTree& t, const Frame& f, int e, Rng& rng) {
    const auto poly = t.polygon2d(e);
    const std::size_t k = 1 + std::size_t(rng.uniform() * double(poly.size() - 2));
    double a = rng.uniform(), b = rng.uniform();
    if (a + b > 1.0) a = 1.0 - a, b = 1.0 - b;
    const Vec2 q = poly[0] + a * (poly[std::min(k, poly.size() - 2)] - poly[0]) +
                   b * (poly[std::min(k, poly.size() - 2) + 1] - poly[0]);
    return f.toWorld(q);
}

void checkScene(const char* name, double tolerance) {
    const Scene s = builtinScene(name);
    const Visibility vis(s);
    HierarchicalOptions o;
    o.boundsEpsilon = 1e-4;  // a coarser hierarchy than the default, for time
    HierarchicalSolver solver(s, vis, o);
    solver.run();
    const std::vector<double> fractions = solver.linkVisibleFractions();
    GatherFoldOptions fo;
    fo.tolerance = tolerance;
    fo.minLeaves = 2;  // more fields, more to check
    fo.raySources = 32;
    const std::unique_ptr<FoldedGather> fg =
        solver.foldedGather(true, {}, fractions, 0.02, true, fo);
    const ElementTree& t = solver.elements();
    ASSERT_GT(fg->elements().size(), 0u) << name;
    Rng rng(7);
    int checked = 0;
    double worst = 0.0, worstRelative = 0.0;
    const std::size_t stride = std::max<std::size_t>(1, fg->elements().size() / 400);
    for (std::size_t i = 0; i < fg->elements().size(); i += stride) {
        const int e = fg->elements()[i];
        const Frame& f = s.patches[std::size_t(t.patch(e))].frame;
        const Color bound = fg->bound(e);
        for (int k = 0; k < 8; ++k) {
            const Vec3 x = pointIn(t, f, e, rng);
            const Color a = fg->at(e, x), b = fg->exact(e, x);
            for (int c = 0; c < 3; ++c) {
                const double d = std::abs(a[c] - b[c]);
                // 1e-12: the rounding of the sum and of the coefficients.
                EXPECT_LE(d, bound[c] + 1e-12 * (std::abs(b[c]) + 1e-300))
                    << name << ", element " << e << ", channel " << c;
                if (bound[c] > 0.0) worst = std::max(worst, d / bound[c]);
                if (b[c] > 0.0) worstRelative = std::max(worstRelative, d / b[c]);
            }
            ++checked;
        }
    }
    std::printf("[ %s ] %zu fields, %d points: largest error %.3g of the bound, %.3g of the "
                "folded value\n",
                name, fg->elements().size(), checked, worst, worstRelative);
    const nlohmann::json st = fg->stats();
    EXPECT_GT(st["links_folded"].get<std::uint64_t>(), 0u);
}

}  // namespace

TEST(FoldedGather, CornellFieldsWithinTheirBound) { checkScene("cornell", 1e-2); }

TEST(FoldedGather, RoomOfBoxesFieldsWithinTheirBound) { checkScene("room-boxes-50", 1e-3); }

TEST(FoldedGather, ToleranceZeroFoldsNothingAndGathersTheSame) {
    const Scene s = builtinScene("cornell");
    const Visibility vis(s);
    HierarchicalOptions o;
    o.boundsEpsilon = 1e-4;
    HierarchicalSolver solver(s, vis, o);
    solver.run();
    GatherFoldOptions fo;
    fo.tolerance = 0.0;
    const std::unique_ptr<FoldedGather> off = solver.foldedGather(true, {}, {}, 0.02, false, fo);
    EXPECT_EQ(off->elements().size(), 0u);
    fo.tolerance = 1e-2;
    const std::unique_ptr<FoldedGather> on = solver.foldedGather(true, {}, {}, 0.02, false, fo);
    EXPECT_GT(on->elements().size(), 0u);
    const int floor = 0;
    const std::vector<Vec3>& v = s.patches[floor].vertices;
    double worst = 0.0;
    for (int i = 0; i < 10; ++i)
        for (int j = 0; j < 10; ++j) {
            const double a = (i + 0.5) / 10, b = (j + 0.5) / 10;
            const Vec3 x = (1 - a) * (1 - b) * v[0] + a * (1 - b) * v[1] + a * b * v[2] +
                           (1 - a) * b * v[3];
            std::uint64_t r0 = 0, r1 = 0, r2 = 0;
            const std::uint64_t seed = std::uint64_t(i * 10 + j);
            const Color h0 = solver.gatherAt(floor, x, true, 4, seed, r0);
            const Color h1 = solver.gatherAt(floor, x, true, 4, seed, r1, 0.02, {}, 1.0, 0, {},
                                             {}, 0, nullptr, off.get());
            EXPECT_EQ(h0.x, h1.x);
            EXPECT_EQ(h0.y, h1.y);
            EXPECT_EQ(h0.z, h1.z);
            EXPECT_EQ(r0, r1);
            // Folded: the same rays (only fully visible links fold here),
            // and the value within a fraction of a percent.
            const Color h2 = solver.gatherAt(floor, x, true, 4, seed, r2, 0.02, {}, 1.0, 0, {},
                                             {}, 0, nullptr, on.get());
            EXPECT_EQ(r0, r2);
            worst = std::max(worst, std::abs(luminance(h2) - luminance(h0)) / luminance(h0));
        }
    std::printf("[ cornell ] floor gather folded against unfolded: largest relative change %.3g\n",
                worst);
    EXPECT_LT(worst, 1e-3);
}

/// room-boxes-50 solved (coarser than the default, for time) with fields
/// over every element of at least 2 leaves, partly visible links folded:
/// nested fields on many paths. Solved once for the tests that read it.
struct FoldedRoom {
    Scene s = builtinScene("room-boxes-50");
    Visibility vis{s};
    HierarchicalSolver solver{s, vis, [] {
                                  HierarchicalOptions o;
                                  o.boundsEpsilon = 1e-4;
                                  return o;
                              }()};
    std::vector<double> fractions;
    std::unique_ptr<FoldedGather> fg;

    FoldedRoom() {
        solver.run();
        fractions = solver.linkVisibleFractions();
        GatherFoldOptions fo;
        fo.minLeaves = 2;
        fo.raySources = 32;
        fg = solver.foldedGather(true, {}, fractions, 0.02, true, fo);
    }
    static const FoldedRoom& get() {
        static const FoldedRoom room;
        return room;
    }
};

TEST(FoldedGather, EachFieldKeepsExactlyTheUnfoldedLinksOfItsPath) {
    // unfoldedAbove(e): the links of e and its ancestors, in the gather's
    // order, less every link that a field on that path folds; checked
    // against the path walked link by link.
    const FoldedRoom& room = FoldedRoom::get();
    const HierarchicalSolver& solver = room.solver;
    const std::unique_ptr<FoldedGather>& fg = room.fg;
    const ElementTree& t = solver.elements();
    const LinkSet& L = solver.links();
    ASSERT_GT(fg->elements().size(), 10u);
    std::size_t kept = 0, folded = 0, nested = 0;
    for (const int f : fg->elements()) {
        std::vector<std::uint8_t> inField(L.size(), 0);
        int fields = 0;
        for (int e = f; e >= 0; e = t.parent(e))
            if (fg->hasField(e)) {
                ++fields;
                for (const std::uint32_t l : fg->links(e)) {
                    // A folded link is received on the path, in one field of it.
                    EXPECT_EQ(inField[l], 0) << "link " << l << " in two fields of one path";
                    inField[l] = 1;
                }
            }
        nested += fields > 1;
        std::vector<std::uint32_t> expect;
        for (int e = f; e >= 0; e = t.parent(e)) {
            if (e + 1 >= int(L.offset.size())) continue;
            for (std::uint32_t l = L.offset[e]; l < L.offset[e + 1]; ++l) {
                if (inField[l])
                    ++folded;
                else
                    expect.push_back(l);
            }
        }
        const std::span<const std::uint32_t> got = fg->unfoldedAbove(f);
        ASSERT_EQ(got.size(), expect.size()) << "field at element " << f;
        for (std::size_t i = 0; i < got.size(); ++i) ASSERT_EQ(got[i], expect[i]) << f << " " << i;
        kept += got.size();
    }
    std::printf("[ room-boxes-50 ] %zu fields (%zu below another): %zu links kept, %zu folded\n",
                fg->elements().size(), nested, kept, folded);
    EXPECT_GT(folded, 0u);
    EXPECT_GT(nested, 0u);
}

TEST(FoldedGather, FactorRowsHoldOnlyTheLinksTheGatherEvaluates) {
    // With fields, gatherFactors leaves out the folded links, and gatherAt
    // given those rows is the gather that evaluates every factor itself,
    // bit for bit.
    const FoldedRoom& room = FoldedRoom::get();
    const Scene& s = room.s;
    const HierarchicalSolver& solver = room.solver;
    const std::vector<double>& fractions = room.fractions;
    const std::unique_ptr<FoldedGather>& fg = room.fg;
    const int floor = 0;
    const std::vector<Vec3>& v = s.patches[floor].vertices;
    std::vector<Vec3> xs;
    for (int i = 0; i < 12; ++i)
        for (int j = 0; j < 12; ++j) {
            const double a = (i + 0.5) / 12, b = (j + 0.5) / 12;
            xs.push_back((1 - a) * (1 - b) * v[0] + a * (1 - b) * v[1] + a * b * v[2] +
                         (1 - a) * b * v[3]);
        }
    std::vector<std::size_t> rowAll, rowFolded;
    const std::vector<double> all = solver.gatherFactors(floor, xs, rowAll);
    const std::vector<double> some = solver.gatherFactors(floor, xs, rowFolded, fg.get());
    EXPECT_LT(some.size(), all.size());
    for (std::size_t i = 0; i < xs.size(); ++i) {
        const std::span<const double> F(some.data() + rowFolded[i],
                                        rowFolded[i + 1] - rowFolded[i]);
        std::uint64_t r0 = 0, r1 = 0;
        GatherCounts c;
        const Color h0 = solver.gatherAt(floor, xs[i], true, 4, i, r0, 0.02, {}, 1.0, 32,
                                         fractions, {}, 0, nullptr, fg.get());
        const Color h1 = solver.gatherAt(floor, xs[i], true, 4, i, r1, 0.02, {}, 1.0, 32,
                                         fractions, F, 0, &c, fg.get());
        EXPECT_EQ(h0.x, h1.x) << i;
        EXPECT_EQ(h0.y, h1.y) << i;
        EXPECT_EQ(h0.z, h1.z) << i;
        EXPECT_EQ(r0, r1) << i;
        // Every link of the path is either read from a field or in the row.
        EXPECT_EQ(c.linksAtLeaf + c.linksAtAncestors, c.linksFolded + F.size()) << i;
    }
}
