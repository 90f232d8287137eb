// Two mechanisms by which the Graz office (issue 13) made rows of the
// hierarchical operator sum past 1 and pass 0 diverge:
//   - coplanar polygons facing the same way that overlap: every receiver's
//     shadow ray stops just short of the source's plane, so it never meets
//     the coplanar twin, and the overlap's solid angle counts twice (the
//     shelves' interpenetrating copies of boxes). Loading cuts the overlap
//     out of one of the two (cutCoplanarOverlaps).
//   - a link whose every shadow ray is blocked, read as visible by the
//     difference estimator where its area-uniform rays missed the kernel's
//     peak (two faces 2 mm apart with a third between). Such a link now
//     carries nothing.
#include <hrad/core/builtin_scenes.h>
#include <hrad/core/error.h>
#include <hrad/core/scene_checks.h>
#include <hrad/core/visibility.h>
#include <hrad/hierarchy/hierarchical_solver.h>

#include <nlohmann/json.hpp>

#include <gtest/gtest.h>

#include <string>

using namespace hrad;
using namespace hrad::hierarchy;

namespace {

HierarchicalOptions coarse() {
    HierarchicalOptions opts;
    opts.oracle = Oracle::BF;
    opts.bfEpsilon = 2e-3;
    opts.minAreaRelative = 1e-3;
    opts.maxPasses = 1;
    return opts;
}

}  // namespace

TEST(CoplanarOverlapSolve, AnOverlappingCopyDivergesTheFurnaceAndTheCutConvergesIt) {
    // The closed cube of reflectance 0.95 with a second polygon over 90% of
    // the wall y = 0, facing the same way: the walls that see it gather that
    // part twice. Per bounce (a, b) -> rho (b, 0.4 f a + 0.8 b) for the
    // copy's share f = 0.9 of the wall: the largest eigenvalue is
    // rho (0.4 + sqrt(0.16 + 0.4 f)) = 1.065.
    const Color rho(0.95);
    Scene s = furnaceScene(1.0, rho, Color(1.0 / kPi));
    s.addPatch({{0, 0, 0}, {0, 0, 0.9}, {1, 0, 0.9}, {1, 0, 0}}, 0, 0);
    std::string message;
    try {
        const Visibility vis(s);
        HierarchicalSolver solver(s, vis, coarse());
        solver.run();
    } catch (const Error& e) {
        message = e.what();
    }
    EXPECT_NE(message.find("hierarchical solve diverges"), std::string::npos) << message;

    EXPECT_EQ(cutCoplanarOverlaps(s), 1u);
    // The copy is the smaller: it stays, the wall keeps the strip above it.
    ASSERT_EQ(s.patches.size(), 7u);
    EXPECT_EQ(checkSceneGeometry(s).coplanarOverlaps, 0u);
    const Visibility vis(s);
    HierarchicalSolver solver(s, vis, coarse());
    solver.run();
    // Furnace: B = E / (1 - rho) = 20 in the area mean, to the oracle's
    // accuracy; the emitted power is absorbed (closed cube: nothing escapes).
    const ElementTree& t = solver.elements();
    double mean = 0.0, area = 0.0;
    for (int e : t.leaves()) {
        mean += t.area(e) * solver.radiosity()[e].x;
        area += t.area(e);
    }
    EXPECT_NEAR(area, 6.0, 1e-9);
    EXPECT_NEAR(mean / area, 1.0 / (1.0 - 0.95), 0.02 / (1.0 - 0.95));
    const nlohmann::json j = solver.stats();
    EXPECT_LT(j["energy_balance"]["relative_imbalance"].get<double>(), 1e-3) << j.dump();
    const double emitted = j["energy_balance"]["emitted"][0].get<double>();
    EXPECT_NEAR(j["energy_balance"]["absorbed"][0].get<double>(), emitted, 0.02 * emitted);
}

TEST(CoplanarOverlapSolve, ALinkWhoseRaysAreAllBlockedCarriesNothing) {
    // A lamp at z = 0 facing up, a white square 2 mm above it facing down,
    // and between them an opaque sheet (a face toward each) larger than
    // both: nothing of the lamp reaches the square. The unoccluded factor
    // is 0.996, and 16 area-uniform ray pairs almost never fall within the
    // few millimetres where the kernel lives, so the difference estimator
    // read the link as nearly all visible.
    Scene s;
    s.materials.push_back(Material{"lamp", Color(0.0), Color(1.0)});
    s.materials.push_back(Material{"white", Color(0.5), Color(0.0)});
    s.files.push_back("test");
    s.addPatch({{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}}, 0);                  // 0: lamp, up
    s.addPatch({{0, 0, 2e-3}, {0, 1, 2e-3}, {1, 1, 2e-3}, {1, 0, 2e-3}}, 1);      // 1: down
    s.addPatch({{-0.1, -0.1, 1e-3}, {-0.1, 1.1, 1e-3}, {1.1, 1.1, 1e-3}, {1.1, -0.1, 1e-3}},
               1);                                                                 // 2: down
    s.addPatch({{-0.1, -0.1, 1e-3}, {1.1, -0.1, 1e-3}, {1.1, 1.1, 1e-3}, {-0.1, 1.1, 1e-3}},
               1);                                                                 // 3: up
    const Visibility vis(s);
    HierarchicalSolver solver(s, vis, coarse());
    solver.run();
    const ElementTree& t = solver.elements();
    const LinkSet& L = solver.links();
    double fromLamp = 0.0, fromSheet = 0.0;
    int lampLinks = 0;
    for (std::size_t l = 0; l < L.size(); ++l) {
        if (t.patch(L.receiver[l]) != 1) continue;
        const int sp = t.patch(L.source[l]);
        if (sp == 0) {
            fromLamp = std::max(fromLamp, double(L.formFactor[l]));
            ++lampLinks;
        }
        if (sp == 3) fromSheet += double(L.formFactor[l]) * t.area(L.receiver[l]);
    }
    EXPECT_EQ(fromLamp, 0.0) << lampLinks << " link(s) from the lamp";
    // The square does see the sheet's upper face (nearly all of its hemisphere).
    EXPECT_GT(fromSheet, 0.9);
    for (int e : t.leaves())
        if (t.patch(e) == 1)  // it sees only the sheet, which sees only it
            EXPECT_LT(solver.radiosity()[e].x, 1e-9) << "element " << e;
}
