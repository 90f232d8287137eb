// The same face twice (a file included twice at the same place, as the
// classic hospital floor does with its furniture) is one surface solved
// twice: every receiver that sees it gathers its light twice. In a closed
// room that is a gain above 1 per bounce, and the solve diverges. Loading
// removes such duplicates with a warning, and a solve that diverges anyway
// stops with a message instead of running out its sweeps.
#include <hrad/core/builtin_scenes.h>
#include <hrad/core/error.h>
#include <hrad/core/mgf_loader.h>
#include <hrad/core/obj_loader.h>
#include <hrad/core/scene_checks.h>
#include <hrad/core/visibility.h>
#include <hrad/hierarchy/hierarchical_method.h>
#include <hrad/hierarchy/hierarchical_solver.h>

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

using namespace hrad;
using namespace hrad::hierarchy;
namespace fs = std::filesystem;

namespace {

HierarchicalOptions coarse() {
    HierarchicalOptions opts;
    opts.oracle = Oracle::BF;
    opts.bfEpsilon = 2e-3;
    opts.minAreaRelative = 1e-3;
    opts.maxPasses = 3;
    return opts;
}

/// A closed room 4 x 4 x 3 facing inward (reflectance 0.7), a lamp under
/// the ceiling, and `furniture` (MGF lines) after it.
std::string room(const std::string& furniture) {
    return "m wall =\n\tc\n\trd 0.7\nm lamp =\n\tc\n\ted 100\n"
           "v a =\n\tp 0 0 0\nv b =\n\tp 4 0 0\nv c =\n\tp 4 4 0\nv d =\n\tp 0 4 0\n"
           "v e =\n\tp 0 0 3\nv f =\n\tp 4 0 3\nv g =\n\tp 4 4 3\nv h =\n\tp 0 4 3\n"
           "m wall\nf a b c d\nf e h g f\nf a e f b\nf b f g c\nf c g h d\nf d h e a\n"
           "v l1 =\n\tp 1.5 1.5 2.99\nv l2 =\n\tp 1.5 2.5 2.99\nv l3 =\n\tp 2.5 2.5 2.99\n"
           "v l4 =\n\tp 2.5 1.5 2.99\nm lamp\nf l1 l2 l3 l4\n" +
           furniture;
}

/// A 1 x 1 x 0.5 block standing on z = 0 (its faces outward, no bottom).
constexpr const char* kBlock =
    "m box =\n\tc\n\trd 0.6\n"
    "v p0 =\n\tp 0 0 0\nv p1 =\n\tp 1 0 0\nv p2 =\n\tp 1 1 0\nv p3 =\n\tp 0 1 0\n"
    "v q0 =\n\tp 0 0 0.5\nv q1 =\n\tp 1 0 0.5\nv q2 =\n\tp 1 1 0.5\nv q3 =\n\tp 0 1 0.5\n"
    "f q0 q1 q2 q3\nf p0 p1 q1 q0\nf p1 p2 q2 q1\nf p2 p3 q3 q2\nf p3 p0 q0 q3\n";

class DuplicateFaces : public ::testing::Test {
  protected:
    void SetUp() override {
        dir_ = fs::temp_directory_path() /
               ("hrad-dup-" + std::to_string(::getpid()) + "-" +
                ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::create_directories(dir_);
        std::ofstream(dir_ / "block.mgf") << kBlock;
    }
    void TearDown() override { fs::remove_all(dir_); }
    Scene load(const std::string& text) {
        Scene s;
        parseMgf(text, (dir_ / "top.mgf").string(), dir_, s);
        validateScene(s);
        return s;
    }
    fs::path dir_;
};

}  // namespace

TEST_F(DuplicateFaces, AFileIncludedTwiceAtOnePlaceLoadsOnce) {
    const Scene once = load(room("i block.mgf -t 1 1 0\ni block.mgf -t 2.5 2.5 0\n"));
    const Scene twice = load(
        room("i block.mgf -t 1 1 0\ni block.mgf -t 2.5 2.5 0\ni block.mgf -t 1 1 0\n"));
    ASSERT_EQ(once.patches.size(), 7u + 10u);
    ASSERT_EQ(twice.patches.size(), once.patches.size());
    for (std::size_t i = 0; i < once.patches.size(); ++i)
        EXPECT_EQ(twice.patches[i].vertices, once.patches[i].vertices) << "patch " << i;
    std::string warning;
    for (const std::string& w : twice.warnings)
        if (w.find("coincide") != std::string::npos) warning = w;
    EXPECT_NE(warning.find("5 polygon(s) coincide with an earlier polygon"), std::string::npos)
        << warning;
    EXPECT_NE(warning.find("block.mgf:"), std::string::npos) << warning;
    EXPECT_NE(warning.find("included twice at the same place"), std::string::npos) << warning;
    for (const std::string& w : once.warnings) EXPECT_EQ(w.find("coincide"), std::string::npos);

    // The same scene, so the same solution.
    const Visibility visOnce(once), visTwice(twice);
    const MeshSolution a = solveHierarchical(once, visOnce, coarse());
    const MeshSolution b = solveHierarchical(twice, visTwice, coarse());
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a.radiosity[i], b.radiosity[i]);
}

TEST_F(DuplicateFaces, ADoubledWallMakesTheFurnaceDivergeAndItsRemovalConverge) {
    // A closed cube of reflectance 0.95 with one wall twice: the wall's
    // radiosity a comes from the other five, b = rho b_in; each other wall
    // sees both copies (F = 0.2 each) and four others (0.8): per bounce
    // (a, b) -> rho (b, 0.4 a + 0.8 b), whose largest eigenvalue is
    // rho (0.4 + sqrt(0.56)) = 1.09: the light grows 9% a bounce.
    const Color rho(0.95);
    Scene doubled = furnaceScene(1.0, rho, Color(1.0 / kPi));
    doubled.patches.push_back(doubled.patches[2]);
    HierarchicalOptions opts = coarse();
    opts.maxPasses = 1;
    std::string message;
    try {
        const Visibility vis(doubled);
        HierarchicalSolver solver(doubled, vis, opts);
        solver.run();
    } catch (const Error& e) {
        message = e.what();
    }
    EXPECT_NE(message.find("hierarchical solve diverges"), std::string::npos) << message;
    EXPECT_NE(message.find("reflectance 0.95"), std::string::npos) << message;

    const SceneGeometryReport r = checkSceneGeometry(doubled);
    EXPECT_EQ(r.coincidentDuplicates, 1u);
    EXPECT_EQ(r.coplanarOverlaps, 0u) << "a duplicate is not also an overlap";
    EXPECT_EQ(removeCoincidentDuplicates(doubled), 1u);
    ASSERT_EQ(doubled.patches.size(), 6u);
    const Visibility vis(doubled);
    HierarchicalSolver solver(doubled, vis, coarse());
    solver.run();
    // Furnace: B = E / (1 - rho) = 20 everywhere, in the area mean to the
    // oracle's accuracy.
    const ElementTree& t = solver.elements();
    double mean = 0.0, area = 0.0;
    for (int e : t.leaves()) {
        mean += t.area(e) * solver.radiosity()[e].x;
        area += t.area(e);
    }
    EXPECT_NEAR(mean / area, 1.0 / (1.0 - 0.95), 0.02 / (1.0 - 0.95));
}
