// The classic MGF scenes state no 'sides': read two-sided, as the
// specification's default has it, their thin objects gather light on both
// sides and, with one radiosity for both sides, re-emit it on each. Above
// a reflectance of about 0.5 the solution then diverges, and the power
// oracle refines every link (the 66-patch cube scene: more than 3 GB).
#include <hrad/core/mgf_loader.h>
#include <hrad/core/visibility.h>
#include <hrad/hierarchy/hierarchical_method.h>

#include <gtest/gtest.h>

#include <string>

using namespace hrad;
using namespace hrad::hierarchy;

namespace {

/// A closed room 4 x 4 x 4 (faces inward, reflectance 0.95, no 'sides'),
/// a 1 x 1 lamp in the ceiling and a 3.5 x 3.5 panel at half height. Read
/// two-sided, the panel (a quarter of the room's area on its two sides)
/// gives the room a gain of about rho (1 - f) + 2 rho^2 f = 1.17 per bounce
/// (f = 0.25, rho = 0.95): it diverges.
const char* kRoomWithPanel = R"(# the link explosion of the classic scenes in miniature
m wall =
	c
	rd 0.95
m lamp =
	c
	ed 1000
v a = 
	p 0 0 0
v b = 
	p 4 0 0
v c = 
	p 4 4 0
v d = 
	p 0 4 0
v e = 
	p 0 0 4
v f = 
	p 4 0 4
v g = 
	p 4 4 4
v h = 
	p 0 4 4
m wall
f a b c d
f e h g f
f a e f b
f b f g c
f c g h d
f d h e a
v p1 = 
	p 0.25 0.25 2
v p2 = 
	p 3.75 0.25 2
v p3 = 
	p 3.75 3.75 2
v p4 = 
	p 0.25 3.75 2
f p1 p2 p3 p4
m lamp
v l1 = 
	p 1.5 1.5 3.99
v l2 = 
	p 1.5 2.5 3.99
v l3 = 
	p 2.5 2.5 3.99
v l4 = 
	p 2.5 1.5 3.99
f l1 l2 l3 l4
)";

}  // namespace

TEST(MgfSides, UnstatedSidesAreOneSidedAndTheRoomConverges) {
    Scene scene;
    parseMgf(kRoomWithPanel, "panel.mgf", ".", scene);
    ASSERT_EQ(scene.patches.size(), 8u);
    for (const Material& m : scene.materials) EXPECT_FALSE(m.twoSided) << m.name;
    bool warned = false;
    for (const std::string& w : scene.warnings)
        warned |= w.find("without 'sides', read one-sided") != std::string::npos;
    EXPECT_TRUE(warned);

    const Visibility vis(scene);
    HierarchicalOptions opts;
    opts.oracle = Oracle::BF;
    opts.bfEpsilon = 1e-3;
    opts.maxPasses = 3;
    opts.maxIterations = 200;
    const MeshSolution m = solveHierarchical(scene, vis, opts);
    // Converged, and bounded as a closed room must be: no surface brighter
    // than the lamp's exitance over 1 - rho. Two-sided, the solve ran into
    // its 200 sweeps with radiosity growing by 17% a bounce.
    EXPECT_LT(m.stats["iterations"].get<int>(), opts.maxIterations * opts.maxPasses);
    const double lamp = maxComponent(scene.exitance(7));
    for (std::size_t i = 0; i < m.size(); ++i)
        EXPECT_LE(maxComponent(m.radiosity[i]), lamp / (1.0 - 0.95)) << "element " << i;
    // Converged it needs 26k links; read two-sided it was still refining
    // after four minutes.
    EXPECT_LT(m.stats["links"]["total"].get<double>(), 1e5);
}

TEST(MgfSides, SidesTwoStaysTwoSided) {
    Scene scene;
    parseMgf(
        "m thin =\n\trd 0.5\n\tsides 2\nm one =\n\trd 0.5\n\tsides 1\n"
        "v a =\n\tp 0 0 0\nv b =\n\tp 1 0 0\nv c =\n\tp 1 1 0\n"
        "m thin\nf a b c\nm one\nf a b c\nm\nf a b c\n",
        "s.mgf", ".", scene);
    ASSERT_EQ(scene.patches.size(), 3u);
    EXPECT_TRUE(scene.material(scene.patches[0]).twoSided);
    EXPECT_FALSE(scene.material(scene.patches[1]).twoSided);
    EXPECT_TRUE(scene.material(scene.patches[2]).twoSided);  // the unnamed absorber
    for (const std::string& w : scene.warnings) EXPECT_EQ(w.find("'sides'"), std::string::npos);
}

TEST(MgfSides, OneWarningNamesEachMaterialOnce) {
    // The classic scenes redefine materials under one name ("m leg =" per
    // table leg): named once in the warning.
    Scene scene;
    parseMgf(
        "v a =\n\tp 0 0 0\nv b =\n\tp 1 0 0\nv c =\n\tp 1 1 0\n"
        "m leg =\n\trd 0.5\nf a b c\nm leg =\n\trd 0.4\nf a b c\n",
        "l.mgf", ".", scene);
    int warnings = 0;
    for (const std::string& w : scene.warnings) {
        if (w.find("'sides'") == std::string::npos) continue;
        ++warnings;
        EXPECT_NE(w.find("1 material(s) without 'sides'"), std::string::npos) << w;
    }
    EXPECT_EQ(warnings, 1);
}
