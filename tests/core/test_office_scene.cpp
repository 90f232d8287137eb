// The cluttered office generator of the clustering scaling scenes (issue 11).
#include <hrad/core/builtin_scenes.h>
#include <hrad/core/error.h>

#include <gtest/gtest.h>

#include <set>

using namespace hrad;

namespace {

bool samePatches(const Scene& a, const Scene& b) {
    if (a.patches.size() != b.patches.size()) return false;
    for (std::size_t i = 0; i < a.patches.size(); ++i)
        if (a.patches[i].vertices != b.patches[i].vertices ||
            a.patches[i].material != b.patches[i].material)
            return false;
    return true;
}

}  // namespace

TEST(OfficeScene, HasExactlyThePolygonsAskedFor) {
    for (const int n : {kOfficeMinPolygons, 1000, 3162, 10000, 31623}) {
        const Scene s = officeScene(n);
        EXPECT_EQ(int(s.patches.size()), n);
    }
    EXPECT_EQ(builtinScene("office-1234").patches.size(), 1234u);
}

TEST(OfficeScene, IsDeterministicInItsSeed) {
    EXPECT_TRUE(samePatches(officeScene(5000, 7), officeScene(5000, 7)));
    EXPECT_FALSE(samePatches(officeScene(5000, 7), officeScene(5000, 8)));
    EXPECT_TRUE(samePatches(builtinScene("office-5000-7"), officeScene(5000, 7)));
    EXPECT_TRUE(samePatches(builtinScene("office-5000"), officeScene(5000, 1)));
}

TEST(OfficeScene, IsMostlyFurnitureOfSmallPartsUnderOneLightPerWorkstation) {
    const Scene s = officeScene(20000);
    int lights = 0, papers = 0;
    double lo = kInf, hi = -kInf;
    std::set<int> groups;
    for (const Patch& p : s.patches) {
        const Material& m = s.materials[std::size_t(p.material)];
        if (m.emission.x > 0.0) {
            ++lights;
            EXPECT_LT(p.frame.n.y, -0.999);  // facing down
        }
        if (m.name == "paper") ++papers;
        lo = std::min(lo, p.area);
        hi = std::max(hi, p.area);
        groups.insert(p.group);
    }
    // One light per workstation of about 300 polygons; the paper that makes
    // up the count is less than one workstation's worth.
    EXPECT_GT(lights, 20000 / 400);
    EXPECT_LT(lights, 20000 / 200);
    EXPECT_LT(papers, 20000 / lights);
    EXPECT_GE(groups.size(), 9u);  // room, light, desk, chair, shelf, books, monitor, lamp, paper
    EXPECT_LT(lo / hi, 1e-5);      // drawer handles against the floor
}

TEST(OfficeScene, EveryBoxFaceLooksOutOfItsBox) {
    // Each furniture part is a box (its bottom left out where it stands on
    // something): the centroid of the part's other faces lies behind each
    // face. Parts are consecutive runs of 5 or 6 patches of one group.
    const Scene s = officeScene(2000);
    int checked = 0;
    for (std::size_t i = 6; i + 6 <= s.patches.size();) {
        const Patch& first = s.patches[i];
        if (s.materials[std::size_t(first.material)].emission.x > 0.0 ||
            s.materials[std::size_t(first.material)].name == "paper") {
            ++i;
            continue;
        }
        // A box's faces: -x, +x, (-y), +y, -z, +z; the run ends where the
        // second face is no longer opposite the first.
        std::size_t n = 6;
        if (glm::dot(s.patches[i + 2].frame.n, s.patches[i + 3].frame.n) > -0.999) n = 5;
        Vec3 c(0.0);
        for (std::size_t k = 0; k < n; ++k) c += s.patches[i + k].centroid;
        c /= double(n);
        for (std::size_t k = 0; k < n; ++k) {
            const Patch& p = s.patches[i + k];
            EXPECT_LT(glm::dot(c - p.centroid, p.frame.n), 0.0) << "patch " << i + k;
        }
        ++checked;
        i += n;
    }
    EXPECT_GT(checked, 200);
}

TEST(OfficeScene, NamesOutsideTheRangeAreNotBuiltIn) {
    EXPECT_TRUE(isBuiltinScene("office-1000"));
    EXPECT_TRUE(isBuiltinScene("office-1000-3"));
    EXPECT_FALSE(isBuiltinScene("office-10"));
    EXPECT_FALSE(isBuiltinScene("office-2000000"));
    EXPECT_FALSE(isBuiltinScene("office-"));
    EXPECT_FALSE(isBuiltinScene("office-1000-"));
    EXPECT_FALSE(isBuiltinScene("office-1000x"));
    EXPECT_THROW(builtinScene("office-10"), Error);
}
