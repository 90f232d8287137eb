// The MGF reader: every entity, transforms and their nesting, includes,
// objects, materials and colours, and the error messages; and the writers
// behind `hrad convert`.
#include <hrad/core/builtin_scenes.h>
#include <hrad/core/error.h>
#include <hrad/core/mgf_color.h>
#include <hrad/core/mgf_loader.h>
#include <hrad/core/obj_loader.h>
#include <hrad/core/scene_file.h>
#include <hrad/core/scene_writer.h>

#include <gtest/gtest.h>

#include "temp_files.h"

#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include <unistd.h>

using namespace hrad;
using hrad::test_files::contains;
using hrad::test_files::countContaining;
namespace fs = std::filesystem;

namespace {

/// A fresh folder per test with MGF files written into it.
class MgfFiles : public hrad::test_files::TempFiles {
  protected:
    Scene load(const std::string& name, const std::string& text, MgfOptions o = {}) {
        Scene s;
        loadMgf(write(name, text), s, o);
        return s;
    }
    /// The message of the InputError that loading throws ("" if none).
    std::string error(const std::string& name, const std::string& text) {
        try {
            load(name, text);
        } catch (const InputError& e) {
            return e.what();
        }
        return "";
    }
    std::string error(const fs::path& p) {
        try {
            Scene s;
            loadMgf(p, s);
        } catch (const InputError& e) {
            return e.what();
        }
        return "";
    }
};

constexpr const char* kSquare = R"(
v a =
	p 0 0 0
v b =
	p 1 0 0
v c =
	p 1 1 0
v d =
	p 0 1 0
)";

double totalArea(const Scene& s) {
    double a = 0;
    for (const Patch& p : s.patches) a += p.area;
    return a;
}

}  // namespace

// ---- colour ---------------------------------------------------------------

TEST(MgfColor, FlatSpectrumIsEqualEnergyWhite) {
    // Checks the colour-matching table: a flat spectrum has x = y = 1/3.
    const std::vector<double> flat{1.0, 1.0};
    const Vec3 xyz = spectrumToXyz(380, 780, flat);
    const double s = xyz.x + xyz.y + xyz.z;
    EXPECT_NEAR(xyz.x / s, 1.0 / 3, 1e-3);
    EXPECT_NEAR(xyz.y / s, 1.0 / 3, 1e-3);
}

TEST(MgfColor, NeutralIsGreyAndPrimariesArePure) {
    const Color w = xyzToLinearRgb(cieXyToXyz(1.0 / 3, 1.0 / 3));
    EXPECT_NEAR(w.x, 1, 1e-12);
    EXPECT_NEAR(w.y, 1, 1e-12);
    EXPECT_NEAR(w.z, 1, 1e-12);
    const Color r = xyzToLinearRgb(cieXyToXyz(0.64, 0.33));
    EXPECT_GT(r.x, 0);
    EXPECT_NEAR(r.y, 0, 1e-12);
    EXPECT_NEAR(r.z, 0, 1e-12);
    const Color g = xyzToLinearRgb(cieXyToXyz(0.30, 0.60));
    EXPECT_NEAR(g.x, 0, 1e-12);
    EXPECT_NEAR(g.z, 0, 1e-12);
    const Color any(0.2, 0.5, 0.7);
    const Color back = xyzToLinearRgb(linearRgbToXyz(any));
    EXPECT_NEAR(glm::length(back - any), 0, 1e-14);
}

TEST(MgfColor, BlackbodyFollowsThePlanckianLocus) {
    // CIE 1931 chromaticities of the Planckian locus (Wyszecki and Stiles).
    const std::map<double, std::pair<double, double>> locus{
        {2856, {0.4476, 0.4074}}, {6504, {0.3135, 0.3236}}, {10000, {0.2807, 0.2884}}};
    for (const auto& [t, xy] : locus) {
        const Vec3 xyz = blackbodyXyz(t);
        const double s = xyz.x + xyz.y + xyz.z;
        EXPECT_NEAR(xyz.x / s, xy.first, 2e-3) << t;
        EXPECT_NEAR(xyz.y / s, xy.second, 2e-3) << t;
        EXPECT_DOUBLE_EQ(xyz.y, 1.0);
    }
}

// ---- syntax and geometry --------------------------------------------------

TEST_F(MgfFiles, CommentsContinuationAndLineEndings) {
    const Scene s = load("a.mgf", std::string("# a comment \\\n still the comment\r\n") + kSquare +
                                      "\rf a b \\\n c d\n");
    ASSERT_EQ(s.patches.size(), 1u);
    EXPECT_NEAR(s.patches[0].area, 1.0, 1e-12);
    // A comment continued onto line 2, kSquare on lines 3-11, an empty line
    // 12 ended by the lone \r, the face continued from line 13 onto 14.
    EXPECT_EQ(s.patches[0].sourceLine, 13);
}

TEST_F(MgfFiles, VerticesAreReadWhenTheFaceIs) {
    const Scene s = load("a.mgf", std::string(kSquare) +
                                      "f a b c d\n"
                                      "v a\n p 0 0 5\n"  // moves a for later faces only
                                      "v e = b\n"        // e starts as a copy of b
                                      "f e c d\n");
    ASSERT_EQ(s.patches.size(), 2u);
    EXPECT_NEAR(s.patches[0].area, 1.0, 1e-12);
    EXPECT_NEAR(s.patches[1].area, 0.5, 1e-12);
    EXPECT_EQ(s.patches[0].normal(), Vec3(0, 0, 1));  // counter-clockwise seen from +z
}

TEST_F(MgfFiles, HolesThroughSeamsAndFh) {
    // A 4 x 4 square with a 2 x 2 hole, once with seam edges (a concave
    // polygon that visits the hole through a repeated edge), once with fh.
    const std::string v = R"(
v o1 =
	p 0 0 0
v o2 =
	p 4 0 0
v o3 =
	p 4 4 0
v o4 =
	p 0 4 0
v h1 =
	p 1 1 0
v h2 =
	p 3 1 0
v h3 =
	p 3 3 0
v h4 =
	p 1 3 0
)";
    const Scene seam = load("seam.mgf", v + "f o1 o2 o3 o4 o1 h1 h4 h3 h2 h1\n");
    EXPECT_NEAR(totalArea(seam), 12.0, 1e-9);
    for (const Patch& p : seam.patches) {
        EXPECT_GT(p.normal().z, 0.99);
        const Vec3 c = p.centroid;
        EXPECT_FALSE(c.x > 1 && c.x < 3 && c.y > 1 && c.y < 3) << "a patch inside the hole";
    }
    // fh with the hole in either orientation.
    for (const char* hole : {"h1 h2 h3 h4", "h1 h4 h3 h2"}) {
        const Scene fh = load("fh.mgf", v + "fh o1 o2 o3 o4 - " + hole + "\n");
        EXPECT_NEAR(totalArea(fh), 12.0, 1e-9) << hole;
    }
}

TEST_F(MgfFiles, CurvedPrimitivesAreTessellatedOutward) {
    const std::string c = "v c =\n\tp 1 2 3\n\tn 0 0 1\nv top =\n\tp 1 2 5\n";
    struct Case {
        std::string entity;
        double area;  // of the exact surface
    };
    const std::vector<Case> cases{
        {"sph c 2", 4 * kPi * 4},
        {"cyl c 1 top", 2 * kPi * 1 * 2},
        {"cone c 1 top 0.5", kPi * 1.5 * std::sqrt(0.25 + 4)},
        {"ring c 0.5 1", kPi * (1 - 0.25)},
        {"ring c 0 1", kPi},
        {"torus c 1 3", 4 * kPi * kPi * 2 * 1},
    };
    const Vec3 centre(1, 2, 3);
    for (const Case& k : cases) {
        for (int q : {2, 8}) {
            MgfOptions o;
            o.quarterDivisions = q;
            const Scene s = load("p.mgf", c + k.entity + "\n", o);
            const double a = totalArea(s);
            // An inscribed tessellation: below the exact area, converging as
            // 1 - O(1/n^2) with n = 4q segments around.
            const double n = 4.0 * q;
            EXPECT_LE(a, k.area * (1 + 1e-9)) << k.entity;
            EXPECT_GE(a, k.area * (1 - 2.5 * (kPi / n) * (kPi / n))) << k.entity << " q " << q;
            for (const Patch& p : s.patches) {
                const Vec3 d = p.centroid - centre;
                if (k.entity.rfind("ring", 0) == 0) {
                    EXPECT_GT(p.normal().z, 0.99) << k.entity;
                } else if (k.entity.rfind("sph", 0) == 0) {
                    EXPECT_GT(glm::dot(p.normal(), d), 0) << k.entity;
                } else if (k.entity.rfind("torus", 0) == 0) {
                    const Vec3 r = glm::normalize(Vec3(d.x, d.y, 0));
                    EXPECT_GT(glm::dot(p.normal(), d - 2.0 * r), 0) << k.entity;
                } else {
                    EXPECT_GT(glm::dot(p.normal(), Vec3(d.x, d.y, 0)), 0) << k.entity;
                }
            }
        }
    }
    // More divisions, more patches: the resolution is the option's.
    MgfOptions coarse, fine;
    coarse.quarterDivisions = 2;
    fine.quarterDivisions = 4;
    EXPECT_EQ(load("s.mgf", c + "sph c 1\n", coarse).patches.size(), 4u * 8u);
    EXPECT_EQ(load("s.mgf", c + "sph c 1\n", fine).patches.size(), 8u * 16u);
    EXPECT_EQ(load("s.mgf", c + "cyl c 1 top\n", MgfOptions{}).patches.size(), 20u);
    // Negative radii face inward.
    for (const Patch& p : load("n.mgf", c + "sph c -2\n").patches)
        EXPECT_LT(glm::dot(p.normal(), p.centroid - centre), 0);
    for (const Patch& p : load("n.mgf", c + "cyl c -1 top\n").patches)
        EXPECT_LT(glm::dot(p.normal(), p.centroid - Vec3(1, 2, p.centroid.z)), 0);
}

TEST_F(MgfFiles, PrismIsAClosedSolid) {
    for (double len : {2.0, -2.0}) {
        const Scene s =
            load("p.mgf", std::string(kSquare) + fmt::format("prism a b c d {}\n", len));
        ASSERT_EQ(s.patches.size(), 6u);
        Vec3 sum(0.0);
        double volume = 0;  // divergence theorem: V = 1/3 sum (c . n) A
        for (const Patch& p : s.patches) {
            sum += p.area * p.normal();
            volume += glm::dot(p.centroid, p.normal()) * p.area / 3;
        }
        EXPECT_NEAR(glm::length(sum), 0, 1e-12);
        // Outward normals give +volume; a negative length turns them inward.
        EXPECT_NEAR(volume, len > 0 ? 2.0 : -2.0, 1e-12) << len;
        // Positive length extrudes behind the given face (which faces +z).
        for (const Patch& p : s.patches) EXPECT_LE(p.centroid.z, len > 0 ? 1e-12 : 2 + 1e-12);
    }
}

// ---- transforms -----------------------------------------------------------

TEST_F(MgfFiles, TransformsComposeAndNest) {
    // -t then -rz 90: the square moves by (1,0,0) then rotates about z.
    Scene s = load("t.mgf", std::string(kSquare) + "xf -t 1 0 0 -rz 90\nf a b c d\nxf\n");
    ASSERT_EQ(s.patches.size(), 1u);
    Bounds3 b;
    for (const Vec3& v : s.patches[0].vertices) b.extend(v);
    EXPECT_NEAR(b.lo.x, -1, 1e-12);
    EXPECT_NEAR(b.hi.x, 0, 1e-12);
    EXPECT_NEAR(b.lo.y, 1, 1e-12);
    EXPECT_NEAR(b.hi.y, 2, 1e-12);

    // Nested: the inner transform applies first; the empty xf closes one.
    s = load("n.mgf", std::string(kSquare) +
                          "xf -t 10 0 0\n"
                          "xf -s 2\nf a b c d\nxf\n"
                          "f a b c d\n"
                          "xf\n"
                          "f a b c d\n");
    ASSERT_EQ(s.patches.size(), 3u);
    EXPECT_NEAR(s.patches[0].area, 4, 1e-12);
    EXPECT_NEAR(s.patches[0].centroid.x, 11, 1e-12);
    EXPECT_NEAR(s.patches[1].centroid.x, 10.5, 1e-12);
    EXPECT_NEAR(s.patches[2].centroid.x, 0.5, 1e-12);

    // Rotations about x and y, counter-clockwise about the axis.
    s = load("r.mgf",
             std::string(kSquare) + "xf -rx 90\nf a b c d\nxf\nxf -ry 90\nf a b c d\nxf\n");
    EXPECT_NEAR(glm::length(s.patches[0].normal() - Vec3(0, -1, 0)), 0, 1e-12);
    EXPECT_NEAR(glm::length(s.patches[1].normal() - Vec3(1, 0, 0)), 0, 1e-12);

    // A mirror keeps the mirror image of the front side.
    for (const auto& [flag, n] : std::vector<std::pair<std::string, Vec3>>{
             {"-mz", Vec3(0, 0, -1)}, {"-mx", Vec3(0, 0, 1)}, {"-my", Vec3(0, 0, 1)}}) {
        s = load("m.mgf", std::string(kSquare) + "xf " + flag + "\nf a b c d\nxf\n");
        EXPECT_NEAR(glm::length(s.patches[0].normal() - n), 0, 1e-12) << flag;
    }
}

TEST_F(MgfFiles, TransformArrays) {
    Scene s = load("a.mgf", std::string(kSquare) + "xf -a 3 -t 2 0 0\nf a b c d\nxf\n");
    ASSERT_EQ(s.patches.size(), 3u);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(s.patches[i].centroid.x, 0.5 + 2 * i, 1e-12);
    // Two dimensions and a final transform after -i 1.
    s = load("b.mgf", std::string(kSquare) +
                          "xf -a 2 -t 2 0 0 -a 3 -t 0 2 0 -i 1 -t 0 0 7\nf a b c d\nxf\n");
    ASSERT_EQ(s.patches.size(), 6u);
    std::set<std::pair<int, int>> cells;
    for (const Patch& p : s.patches) {
        EXPECT_NEAR(p.centroid.z, 7, 1e-12);
        cells.insert({int(std::lround(p.centroid.x - 0.5)), int(std::lround(p.centroid.y - 0.5))});
    }
    EXPECT_EQ(cells.size(), 6u);
    EXPECT_TRUE(cells.count({2, 4}));
    // -i N repeats.
    s = load("c.mgf", std::string(kSquare) + "xf -i 3 -t 1 0 0\nf a b c d\nxf\n");
    EXPECT_NEAR(s.patches[0].centroid.x, 3.5, 1e-12);
}

TEST_F(MgfFiles, UnbalancedTransformsAreErrors) {
    EXPECT_NE(error("u.mgf", std::string(kSquare) + "xf -t 1 0 0\nf a b c d\n")
                  .find("u.mgf:10: transform 'xf' is not closed"),
              std::string::npos);
    EXPECT_NE(error("e.mgf", std::string(kSquare) + "f a b c d\nxf\n")
                  .find("e.mgf:11: 'xf' closes no transform"),
              std::string::npos);
    EXPECT_NE(error("x.mgf", std::string(kSquare) + "xf -q 1\nf a b c d\nxf\n")
                  .find("unknown transform argument '-q'"),
              std::string::npos);
}

// ---- includes -------------------------------------------------------------

TEST_F(MgfFiles, IncludesAreRelativeAndTransformed) {
    write("parts/leaf.mgf", std::string(kSquare) + "f a b c d\n");
    write("parts/mid.mgf", "i leaf.mgf -t 0 0 1\n");  // relative to parts/
    const Scene s = load("top.mgf", "i parts/mid.mgf -a 2 -t 5 0 0\n");
    ASSERT_EQ(s.patches.size(), 2u);
    EXPECT_NEAR(s.patches[0].centroid.z, 1, 1e-12);
    EXPECT_NEAR(s.patches[1].centroid.x, 5.5, 1e-12);
    EXPECT_EQ(s.files.size(), 3u);
}

TEST_F(MgfFiles, ErrorsNameTheIncludeChain) {
    write("inner.mgf", "v a =\n\tp 0 0 0\nf a b c\n");
    write("mid.mgf", "# mid\ni inner.mgf\n");
    const std::string e = error(write("top.mgf", "\n\ni mid.mgf\n"));
    EXPECT_NE(e.find("inner.mgf:3: vertex 'b' is not defined (included from "), std::string::npos)
        << e;
    EXPECT_NE(e.find("mid.mgf:2, from "), std::string::npos) << e;
    EXPECT_NE(e.find("top.mgf:3)"), std::string::npos) << e;

    EXPECT_NE(error("m.mgf", "i nowhere.mgf\n").find("m.mgf:1: included file"), std::string::npos);
    EXPECT_NE(error("m.mgf", "i nowhere.mgf\n").find("not found"), std::string::npos);
    write("loop_b.mgf", "i loop_a.mgf\n");
    const std::string loop = error(write("loop_a.mgf", "i loop_b.mgf\n"));
    EXPECT_NE(loop.find("loop_b.mgf:1: include loop"), std::string::npos) << loop;
    EXPECT_NE(loop.find("included from "), std::string::npos) << loop;
    EXPECT_NE(error("self.mgf", "i self.mgf\n").find("include loop"), std::string::npos);
}

// A file included twice with different transforms can lay a face of one
// instance onto a face of the other (two cubicles sharing a wall): the
// duplicate warning names each copy by its face and its include instance.
TEST_F(MgfFiles, DuplicatesNameTheirIncludeInstance) {
    auto warning = [](const Scene& s, const std::string& what) {
        for (const std::string& w : s.warnings)
            if (w.find(what) != std::string::npos) return w;
        return std::string();
    };
    write("cubicle.mgf",
          "v a =\n\tp 0 0 0\nv b =\n\tp 0 1 0\nv c =\n\tp 0 1 1\nv d =\n\tp 0 0 1\n"  // 1-8
          "v e =\n\tp 1 0 0\nv f =\n\tp 1 1 0\nv g =\n\tp 1 1 1\nv h =\n\tp 1 0 1\n"  // 9-16
          "f a b c d\n"    // 17: the wall at x = 0
          "f e f g h\n");  // 18: the wall at x = 1, facing the same way
    const SceneSource two = loadSceneSource(
        write("room.mgf", "# two cubicles side by side\ni cubicle.mgf\n\ni cubicle.mgf -t 1 0 0\n")
            .string());
    // The second instance's wall at x = 1 (line 17) is the first one's (line 18).
    // The unnamed material is two-sided: three surfaces, six patches.
    EXPECT_EQ(two.scene.patches.size(), 6u);
    const std::string w = warning(two.scene, "coincide");
    EXPECT_NE(w.find("1 polygon(s)"), std::string::npos) << w;
    EXPECT_NE(w.find("cubicle.mgf:18, included from "), std::string::npos) << w;
    EXPECT_NE(w.find("room.mgf:2 and "), std::string::npos) << w;
    EXPECT_NE(w.find("cubicle.mgf:17, included from "), std::string::npos) << w;
    EXPECT_NE(w.find("room.mgf:4)"), std::string::npos) << w;
    EXPECT_EQ(w.find("included twice at the same place"), std::string::npos) << w;

    // The same by an array transform: one 'i' line, two instances.
    const SceneSource arr =
        loadSceneSource(write("row.mgf", "i cubicle.mgf -a 2 -t 1 0 0\n").string());
    EXPECT_EQ(arr.scene.patches.size(), 6u);
    const std::string a = warning(arr.scene, "coincide");
    EXPECT_NE(a.find("cubicle.mgf:18, included from "), std::string::npos) << a;
    EXPECT_NE(a.find("row.mgf:1 [instance 1 of 2] and "), std::string::npos) << a;
    EXPECT_NE(a.find("cubicle.mgf:17, included from "), std::string::npos) << a;
    EXPECT_NE(a.find("row.mgf:1 [instance 2 of 2])"), std::string::npos) << a;

    // Included twice at one place: one face twice, said so.
    const SceneSource same = loadSceneSource(
        write("twice.mgf", "i cubicle.mgf\n# again\ni cubicle.mgf\n").string());
    EXPECT_EQ(same.scene.patches.size(), 4u);
    const std::string s = warning(same.scene, "coincide");
    EXPECT_NE(s.find("2 polygon(s)"), std::string::npos) << s;
    EXPECT_NE(s.find("cubicle.mgf:17, included from "), std::string::npos) << s;
    EXPECT_NE(s.find("twice.mgf:1 and "), std::string::npos) << s;
    EXPECT_NE(s.find("twice.mgf:3"), std::string::npos) << s;
    EXPECT_NE(s.find("included twice at the same place"), std::string::npos) << s;

    // Faces of the top file name no chain; the patches keep their instance.
    const Scene top = load("flat.mgf", std::string(kSquare) + "f a b c d\n");
    EXPECT_EQ(top.patches[0].sourceInclude, -1);
    EXPECT_TRUE(top.includeChains.empty());
    ASSERT_EQ(two.scene.patches.size(), 6u);
    std::set<int> instances;
    for (const Patch& p : two.scene.patches) instances.insert(p.sourceInclude);
    EXPECT_EQ(instances, (std::set<int>{0, 1}));
    EXPECT_EQ(two.scene.includeChains.size(), 2u);
}

// ---- objects, materials, colours ------------------------------------------

TEST_F(MgfFiles, ObjectsKeepTheirPath) {
    const Scene s = load("o.mgf", std::string(kSquare) +
                                      "f a b c d\n"
                                      "o desk\nf a b c d\n"
                                      "o drawer\no handle\nf a b c d\no\no\n"
                                      "f a b c d\no\nf a b c d\n");
    ASSERT_EQ(s.patches.size(), 5u);
    auto path = [&](int i) {
        return s.patches[i].group < 0 ? std::string() : s.groups[s.patches[i].group];
    };
    EXPECT_EQ(path(0), "");
    EXPECT_EQ(path(1), "desk");
    EXPECT_EQ(path(2), "desk/drawer/handle");
    EXPECT_EQ(path(3), "desk");
    EXPECT_EQ(path(4), "");
    EXPECT_NE(error("c.mgf", "o\n").find("c.mgf:1: 'o' closes no object"), std::string::npos);
}

TEST_F(MgfFiles, MaterialsInheritAndTheUnnamedOneAbsorbs) {
    const Scene s = load("m.mgf", std::string(kSquare) +
                                      "f a b c d\n"  // the unnamed material
                                      "m grey =\n\trd 0.5\n\tsides 1\n"
                                      "m red = grey\n\tc\n\tcxy 0.64 0.33\n\trd 0.1\n"
                                      "m lamp =\n\tc\n\tcct 2856\n\ted 100\n"
                                      "m grey\nf a b c d\n"
                                      "m red\nf a b c d\n"
                                      "m lamp\nf a b c d\n"
                                      "m grey\n\tc\n\trd 0.25\nf a b c d\n"
                                      "m\n\trd 0.3\nf a b c d\n");
    ASSERT_EQ(s.patches.size(), 6u);
    const Material& unnamed = s.material(s.patches[0]);
    EXPECT_EQ(unnamed.name, "unnamed");
    EXPECT_EQ(unnamed.reflectance, Color(0.0));
    EXPECT_TRUE(unnamed.twoSided);  // MGF surfaces are two-sided by default
    const Material& grey = s.material(s.patches[1]);
    EXPECT_EQ(grey.name, "grey");
    EXPECT_NEAR(grey.reflectance.x, 0.5, 1e-12);
    EXPECT_NEAR(grey.reflectance.z, 0.5, 1e-12);
    EXPECT_FALSE(grey.twoSided);
    const Material& red = s.material(s.patches[2]);
    EXPECT_FALSE(red.twoSided);  // inherited from grey
    EXPECT_NEAR(glm::dot(linearRgbToXyz(red.reflectance), Vec3(0, 1, 0)), 0.1, 1e-12);
    EXPECT_NEAR(red.reflectance.y, 0, 1e-12);
    const Material& lamp = s.material(s.patches[3]);
    // ed is lm/m^2: radiance = ed / (179 pi) at luminance 1.
    EXPECT_NEAR(linearRgbToXyz(lamp.emission).y, 100 / (179 * kPi), 1e-12);
    EXPECT_GT(lamp.emission.x, lamp.emission.z);  // 2856 K is reddish
    // A changed material is a new one; earlier faces keep the old values.
    const Material& grey2 = s.material(s.patches[4]);
    EXPECT_EQ(grey2.name, "grey.2");
    EXPECT_NEAR(grey2.reflectance.y, 0.25, 1e-12);
    EXPECT_NEAR(s.material(s.patches[1]).reflectance.y, 0.5, 1e-12);
    EXPECT_EQ(s.material(s.patches[5]).name, "unnamed.2");
}

TEST_F(MgfFiles, ColourMixAndSpectrum) {
    const Scene s = load("c.mgf", std::string(kSquare) +
                                      "c r =\n\tcxy 0.64 0.33\nc g =\n\tcxy 0.30 0.60\n"
                                      "c y =\n\tcmix 1 r 1 g\n"
                                      "c flat =\n\tcspec 400 700 1 1 1 1\n"
                                      "m a =\n\tc y\n\trd 0.4\nm b =\n\tc flat\n\trd 0.4\n"
                                      "m a\nf a b c d\nm b\nf a b c d\n");
    const Color a = s.material(s.patches[0]).reflectance;
    // Equal luminances of red and green: the mix has no blue, luminance 0.4.
    EXPECT_NEAR(a.z, 0, 1e-12);
    EXPECT_NEAR(linearRgbToXyz(a).y, 0.4, 1e-12);
    const Color b = s.material(s.patches[1]).reflectance;
    EXPECT_NEAR(linearRgbToXyz(b).y, 0.4, 1e-12);
    EXPECT_LT(std::abs(b.x - b.z), 0.15);  // a flat visible band is near neutral
}

TEST_F(MgfFiles, DroppedPropertiesAndUnknownEntitiesWarnOnce) {
    const Scene s = load("w.mgf", std::string(kSquare) +
                                      "m glass =\n\trd 0.1\n\trs 0.04 0\n\tts 0.8 0\n\tir 1.5 0\n"
                                      "m glass\nf a b c d\nf a b c d\n"
                                      "ies lamp.ies\nies lamp2.ies\n"
                                      "frob 1 2\nfrob 3\n"
                                      "f a b c d\n");
    EXPECT_EQ(countContaining(s.warnings, "'glass' rs"), 1);
    EXPECT_TRUE(contains(s.warnings,
                         "w.mgf:16: 1 material(s) with specular or transmitted light, "
                         "dropped"));
    EXPECT_TRUE(contains(
        s.warnings, "'glass' rs 0.04 ts 0.8 (0.84 of the incident energy), index of refraction"));
    EXPECT_TRUE(contains(s.warnings, "index of refraction ir ignored"));
    EXPECT_EQ(countContaining(s.warnings, "'ies' is not supported"), 1);
    EXPECT_EQ(countContaining(s.warnings, "unknown MGF entity 'frob'"), 1);
    EXPECT_TRUE(contains(s.warnings, "w.mgf:20: unknown MGF entity 'frob'"));
}

// Saturated MGF colours that leave the Rec. 709 gamut (RenderPark's scenes
// have several) are desaturated toward their grey: luminance and hue stay.
TEST_F(MgfFiles, OutOfGamutColoursKeepLuminanceAndHue) {
    const Scene s = load("g.mgf", std::string(kSquare) +
                                      "m red =\n\tc\n\t\tcxy 0.75 0.1\n\trd 0.29\n"
                                      "m green =\n\tc\n\t\tcxy 0.0 0.38\n\trd 0.12\n"
                                      "m lamp =\n\tc\n\t\tcxy 0.0 0.38\n\ted 100\n"
                                      "m red\nf a b c d\nm green\nf a b c d\nm lamp\nf a b c d\n");
    for (int k = 0; k < 3; ++k) {
        const Material& m = s.material(s.patches[k]);
        const Color c = k < 2 ? m.reflectance : m.emission;
        const Vec3 xyz = k == 0 ? cieXyToXyz(0.75, 0.1) : cieXyToXyz(0.0, 0.38);
        const Color raw = xyzToLinearRgb(xyz);
        const double y = k == 0 ? 0.29 : k == 1 ? 0.12 : 100 / (179 * kPi);
        EXPECT_NEAR(linearRgbToXyz(c).y, y, 1e-12) << m.name;
        EXPECT_GE(glm::min(c.x, glm::min(c.y, c.z)), 0.0) << m.name;
        if (k < 2) {
            EXPECT_LE(glm::max(c.x, glm::max(c.y, c.z)), 0.99) << m.name;
        }
        // Hue kept: the offsets from the grey are proportional to the raw ones.
        const Color d = c - Color(y), r = raw - Color(1.0);
        EXPECT_NEAR(d.x * r.y, d.y * r.x, 1e-9 * y) << m.name;
        EXPECT_NEAR(d.z * r.y, d.y * r.z, 1e-9 * y) << m.name;
    }
    ASSERT_EQ(countContaining(s.warnings, "outside the Rec. 709 gamut"), 1);
    EXPECT_TRUE(contains(s.warnings, "g.mgf:13: 3 material colour(s) outside the Rec. 709 gamut"));
    // In gamut: unchanged.
    EXPECT_EQ(desaturateIntoGamut(Color(0.2, 0.5, 0.7), 0.99), Color(0.2, 0.5, 0.7));
}

// One concave-split warning per file, with the file's count, as for OBJ.
TEST_F(MgfFiles, ConcaveSplitsWarnOncePerFile) {
    const std::string ell =
        "v p0 =\n\tp 0 0 0\nv p1 =\n\tp 2 0 0\nv p2 =\n\tp 2 1 0\n"
        "v p3 =\n\tp 1 1 0\nv p4 =\n\tp 1 2 0\nv p5 =\n\tp 0 2 0\n";
    write("inner.mgf", ell + "f p0 p1 p2 p3 p4 p5\n");
    const Scene s = load("top.mgf", ell +
                                        "f p0 p1 p2 p3 p4 p5\nf p0 p1 p2 p3 p4 p5\n"
                                        "i inner.mgf -t 0 0 1\ni inner.mgf -t 0 0 2\n");
    EXPECT_EQ(countContaining(s.warnings, "concave polygon split"), 2);
    EXPECT_TRUE(contains(s.warnings,
                         "top.mgf:13: concave polygon split into triangles (2 concave "
                         "polygons in the file)"));
    EXPECT_TRUE(contains(s.warnings,
                         "inner.mgf:13: concave polygon split into triangles (2 concave "
                         "polygons in the file)"));
}

TEST_F(MgfFiles, BadInputNamesFileAndLine) {
    const std::string sq(kSquare);  // 9 lines
    const std::vector<std::pair<std::string, std::string>> cases{
        {"v a =\n\tp nan 0 0\n", "b.mgf:2: coordinate 'nan' is not finite"},
        {"v a =\n\tp 1 2\n", "b.mgf:2: 'p' takes 3 numbers"},
        {"v a =\n\tp 1e999 0 0\n", "b.mgf:2: coordinate '1e999' is out of range"},
        {sq + "v e =\n\tp 2 0 0\nf a b e\n", "b.mgf:12: polygon has zero or near-zero area"},
        {sq + "f a a b\n", "b.mgf:10: polygon has fewer than 3 distinct vertices"},
        {sq + "f a b\n", "b.mgf:10: face with 2 vertices"},
        {sq + "f a b q\n", "b.mgf:10: vertex 'q' is not defined"},
        {"m x\n", "b.mgf:1: material 'x' is not defined"},
        {"m x = y\n", "b.mgf:1: material 'y' (the base of 'x') is not defined"},
        {"m x =\n\trd 1\n", "b.mgf:2: material 'x': reflectance rd 1 is not below 1"},
        {"m x =\n\ted -1\n", "b.mgf:2: 'ed' -1 is negative"},
        {"c x =\n\tcxy 0.8 0.5\n", "b.mgf:2: chromaticity (0.8, 0.5) is not a colour"},
        {"c x =\n\tcspec 300 350 1 1\nm y =\n\tc x\n\trd 0.5\n",
         "b.mgf:5: colour 'x' (its 'cspec' at "},
        {"m x =\n\tsides 3\n", "b.mgf:2: 'sides' must be 1 or 2"},
        {sq + "sph a 0\n", "b.mgf:10: sphere radius is zero"},
        {sq + "ring a 0 1\n", "b.mgf:10: the centre vertex 'a' of 'ring' needs a normal"},
        {sq + "cone a 1 b -1\n", "b.mgf:10: cone radii of opposite signs"},
        {sq + "xf -s 0\nf a b c\nxf\n", "b.mgf:10: scale factor 0 must be positive"},
        {"# only a comment\n", "no surfaces"},
    };
    for (const auto& [text, want] : cases) {
        const std::string e = error("b.mgf", text);
        EXPECT_NE(e.find(want), std::string::npos) << "want '" << want << "', got '" << e << "'";
    }
    std::ofstream(dir_ / "bin.mgf", std::ios::binary) << std::string("f a\0b", 5);
    EXPECT_NE(error(dir_ / "bin.mgf").find("binary data"), std::string::npos);
    EXPECT_NE(error(dir_ / "none.mgf").find("not found"), std::string::npos);
}

// A colour library may define basis spectra that go negative, as CIE
// daylight's S1 and S2 do (they are mixed into S0, never used alone). The
// definition loads; only a material that uses such a colour is an error.
TEST_F(MgfFiles, NegativeSpectralSamplesLoadUntilUsed) {
    const std::string sq = std::string(kSquare) + "f a b c d\n";
    const std::string lib =
        "c s1 =\n\tcspec 380 780 1 -1 -1 -1 1\n"     // negative luminance
        "c dip =\n\tcspec 380 780 1 1 -0.2 1 1\n";  // one negative sample, Y > 0
    write("lib.mgf", lib);
    // Defined and unused, or used with rd 0 (an emitter's reflectance): loads.
    const Scene s = load("a.mgf", "i lib.mgf\nm e =\n\tc s1\n\trd 0\n\tc\n\ted 5\n" + sq);
    EXPECT_EQ(s.patches.size(), 1u);
    // A positive-luminance spectrum with a negative sample is a colour.
    EXPECT_EQ(load("b.mgf", "i lib.mgf\nm d =\n\tc dip\n\trd 0.4\n" + sq).patches.size(), 1u);
    // Using the negative-luminance one names the use and the definition.
    const std::string e = error("c.mgf", "i lib.mgf\nm x =\n\tc s1\n\trd 0.5\n" + sq);
    EXPECT_NE(e.find("c.mgf:4: colour 's1' (its 'cspec' at "), std::string::npos) << e;
    EXPECT_NE(e.find("lib.mgf:2) has no positive luminance"), std::string::npos) << e;
    EXPECT_NE(error("d.mgf", "i lib.mgf\nc m =\n\tcmix 1 dip 1 s1\n" + sq)
                  .find("d.mgf:3: colour 's1'"),
              std::string::npos);
    EXPECT_NE(error("e.mgf", "i lib.mgf\nm l =\n\tc s1\n\ted 3\n" + sq)
                  .find("e.mgf:4: colour 's1'"),
              std::string::npos);
}

// cxy with y = 0 is in the specification's range but has no luminance; a
// classic scene colours a box "blue" with cxy 0 0. It reads as the most
// saturated colour of its hue at the material's reflectance, with a warning.
TEST_F(MgfFiles, ChromaticityWithZeroYIsTheSaturatedLimit) {
    const std::string sq = std::string(kSquare) + "f a b c d\n";
    const Scene s = load("a.mgf", "c blue =\n\tcxy 0 0\nm b =\n\tc blue\n\trd 0.5\n" + sq);
    ASSERT_EQ(s.patches.size(), 1u);
    const Color r = s.materials[s.patches[0].material].reflectance;
    // The luminance of the reflectance is rd (the gamut mapping keeps it).
    EXPECT_NEAR(linearRgbToXyz(r).y, 0.5, 1e-9);
    EXPECT_GT(r.z, r.y);
    EXPECT_GT(r.z, r.x);
    EXPECT_GE(std::min({r.x, r.y, r.z}), 0.0);
    EXPECT_LE(std::max({r.x, r.y, r.z}), 0.99 + 1e-12);
    EXPECT_TRUE(contains(s.warnings, "a.mgf:2: chromaticity (0, 0) has no luminance (y = 0)"));
    EXPECT_NE(error("b.mgf", "c x =\n\tcxy 0.5 -0.1\n").find("b.mgf:2: chromaticity (0.5, "
                                                            "-0.1) is not a colour"),
              std::string::npos);
}

TEST_F(MgfFiles, SceneFilesAndTheDivisionsOption) {
    write("s.mgf", "v c =\n\tp 0 0 0\n\tn 0 0 1\nm l =\n\ted 10\nring c 0 1\n");
    write("s.toml", "[[mesh]]\nfile = \"s.mgf\"\n[options]\nmgf-divisions = 3\n");
    EXPECT_EQ(loadSceneSource((dir_ / "s.mgf").string()).scene.patches.size(), 1u);
    const SceneSource t = loadSceneSource((dir_ / "s.toml").string());
    ASSERT_EQ(t.scene.patches.size(), 1u);
    EXPECT_EQ(t.scene.patches[0].vertices.size(), 12u);  // 4 x 3 segments
    SceneLoadOptions cli;
    cli.mgfDivisions = 2;
    EXPECT_EQ(loadSceneSource((dir_ / "s.toml").string(), cli).scene.patches[0].vertices.size(),
              8u);
    EXPECT_EQ(loadSceneSource((dir_ / "s.mgf").string(), cli).scene.patches[0].vertices.size(), 8u);
}

// A reflectance of 1 creates energy: refused, unless a clamp is asked for
// (published scenes say rd 1), which lowers it to the clamp with one warning.
TEST_F(MgfFiles, ReflectanceOfOneIsRefusedOrClamped) {
    const std::string text = std::string(kSquare) +
                             "m white =\n\tc\n\trd 1\nm grey =\n\tc\n\trd 0.5\n"
                             "m white\nf a b c d\nm grey\nf a b c d\n";
    EXPECT_NE(error("r.mgf", text).find("--mgf-clamp-reflectance"), std::string::npos);
    MgfOptions o;
    o.clampReflectance = 0.9;
    const Scene s = load("r.mgf", text, o);
    ASSERT_EQ(s.patches.size(), 2u);
    const Color white = s.material(s.patches[0]).reflectance;
    const Color grey = s.material(s.patches[1]).reflectance;
    EXPECT_NEAR(linearRgbToXyz(white).y, 0.9, 1e-12);
    EXPECT_LT(glm::max(white.x, glm::max(white.y, white.z)), 1.0);
    EXPECT_NEAR(linearRgbToXyz(grey).y, 0.5, 1e-12);  // below 1: unchanged
    ASSERT_EQ(countContaining(s.warnings, "reflectance rd of 1 or more"), 1);
    EXPECT_TRUE(contains(s.warnings, "1 material(s) with reflectance rd of 1 or more, read as "
                                     "rd 0.9 (--mgf-clamp-reflectance): 'white'"));
    // The same through a scene file's [options], and its bad values.
    write("r.toml", "[[mesh]]\nfile = \"r.mgf\"\n[options]\nmgf-clamp-reflectance = 0.9\n");
    EXPECT_NO_THROW(loadSceneSource((dir_ / "r.toml").string()));
    write("b.toml", "[[mesh]]\nfile = \"r.mgf\"\n[options]\nmgf-clamp-reflectance = 1.0\n");
    EXPECT_THROW(loadSceneSource((dir_ / "b.toml").string()), InputError);
    o.clampReflectance = 1.0;
    EXPECT_THROW(load("r.mgf", text, o), Error);
}

// ---- writers --------------------------------------------------------------

TEST_F(MgfFiles, ConvertRoundTripsKeepObjectsAndMaterials) {
    const Scene cornell = builtinScene("cornell");
    writeMgf(cornell, dir_ / "c.mgf");
    Scene m;
    loadMgf(dir_ / "c.mgf", m);
    writeObj(m, dir_ / "c.obj");
    Scene o;
    loadObj(dir_ / "c.obj", o);
    for (const Scene* s : {&m, &o}) {
        ASSERT_EQ(s->patches.size(), cornell.patches.size());
        ASSERT_EQ(s->materials.size(), cornell.materials.size());
        for (std::size_t i = 0; i < cornell.patches.size(); ++i) {
            const Patch& a = cornell.patches[i];
            const Patch& b = s->patches[i];
            ASSERT_EQ(a.vertices.size(), b.vertices.size());
            for (std::size_t k = 0; k < a.vertices.size(); ++k)
                EXPECT_NEAR(glm::length(a.vertices[k] - b.vertices[k]), 0, 1e-9);
            const Material& ma = cornell.material(a);
            const Material& mb = s->material(b);
            EXPECT_EQ(ma.name, mb.name);
            EXPECT_NEAR(glm::length(ma.reflectance - mb.reflectance), 0, 1e-12);
            EXPECT_NEAR(glm::length(ma.emission - mb.emission), 0,
                        1e-12 * glm::length(ma.emission));
            EXPECT_EQ(ma.twoSided, mb.twoSided);
            const std::string ga = a.group < 0 ? "" : cornell.groups[a.group];
            const std::string gb = b.group < 0 ? "" : s->groups[b.group];
            EXPECT_EQ(ga, gb);
        }
    }
    // Nested MGF objects survive OBJ and come back as the same paths.
    const Scene nested =
        load("n.mgf", std::string(kSquare) + "o desk\no drawer\nf a b c d\no\nf a b c d\no\n");
    writeObj(nested, dir_ / "n.obj");
    writeMgf(nested, dir_ / "n2.mgf");
    Scene back;
    loadMgf(dir_ / "n2.mgf", back);
    ASSERT_EQ(back.patches.size(), 2u);
    EXPECT_EQ(back.groups[back.patches[0].group], "desk/drawer");
    EXPECT_EQ(back.groups[back.patches[1].group], "desk");
    Scene fromObj;
    loadObj(dir_ / "n.obj", fromObj);
    EXPECT_EQ(fromObj.groups[fromObj.patches[0].group], "desk/drawer");
}
