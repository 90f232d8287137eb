// Wedges only from the emitters that light an occluder feature most
// (DiscontinuityOptions::emittersPerFeature, emitterShare).
#include <hrad/core/builtin_scenes.h>
#include <hrad/discontinuity/discontinuity.h>

#include <gtest/gtest.h>

#include "dm_checks.h"

#include <cstring>

using namespace hrad;
using namespace hrad::dm;

namespace {

/// Floor [-5, 5]^2 at z = 0, a bright unit light at z = 4 above a square
/// occluder at z = 2, and `dim` more lights of 1/100 the exitance each,
/// at z = 4 along the floor's far edge.
Scene lightsScene(int dim) {
    Scene s;
    s.materials.push_back(Material{"white", Color(0.5), Color(0.0)});
    s.materials.push_back(Material{"light", Color(0.0), Color(1.0)});
    s.materials.push_back(Material{"dim", Color(0.0), Color(0.01)});
    s.addPatch(square(0, 0, 0, 5, 0, true), 0);
    s.addPatch(square(0, 0, 4, 0.5, 0, false), 1);
    s.addPatch(square(0.2, 0.1, 2, 0.4, 0.5, false), 0);
    for (int k = 0; k < dim; ++k) s.addPatch(square(-4.5 + 1.0 * k, 4.5, 4, 0.2, 0, false), 2);
    return s;
}

std::vector<DiscontinuitySegment> wedgeSegments(const DiscontinuitySet& set, int emitter) {
    std::vector<DiscontinuitySegment> out;
    for (const auto& segs : set.perPatch)
        for (const auto& s : segs)
            if (s.order > 0 && (emitter < 0 || s.emitter == emitter)) out.push_back(s);
    return out;
}

bool sameSegments(const std::vector<DiscontinuitySegment>& a,
                  const std::vector<DiscontinuitySegment>& b) {
    if (a.size() != b.size()) return false;
    for (std::size_t i = 0; i < a.size(); ++i)
        if (std::memcmp(&a[i].a3, &b[i].a3, sizeof(Vec3)) != 0 ||
            std::memcmp(&a[i].b3, &b[i].b3, sizeof(Vec3)) != 0 || a[i].patch != b[i].patch ||
            a[i].featureA != b[i].featureA || a[i].featureB != b[i].featureB)
            return false;
    return true;
}

}  // namespace

TEST(WedgeSelection, KeepsTheDominantEmittersSegmentsExactlyAndDropsTheDimOnes) {
    const Scene s = lightsScene(10);
    DiscontinuityOptions all;
    all.emittersPerFeature = 0;
    const DiscontinuitySet everything = computeDiscontinuities(s, all);
    const DiscontinuitySet selected = computeDiscontinuities(s);
    // The bright light's shadow of the occluder: the same segments, bit for bit.
    const auto bright = wedgeSegments(everything, 1);
    ASSERT_GT(bright.size(), 8u);
    EXPECT_TRUE(sameSegments(bright, wedgeSegments(selected, 1)));
    // The dim lights give the occluder (4 * 0.04 / 16)/100 or less of the
    // bright one's light each, well under the 5% share: they cast wedges
    // with every emitter, none with the selection.
    EXPECT_GT(wedgeSegments(everything, -1).size(), bright.size());
    EXPECT_EQ(wedgeSegments(selected, -1).size(), bright.size());
    EXPECT_GT(selected.stats.featuresUnselected, 0);
    EXPECT_EQ(everything.stats.featuresUnselected, 0);
    // D0 segments never depend on the emitters.
    EXPECT_EQ(selected.stats.segmentsByOrder[0], everything.stats.segmentsByOrder[0]);
}

TEST(WedgeSelection, ManyEqualEmittersCastFromAtMostKPerFeature) {
    // Ten equal lights in a row: each occluder feature takes the k that
    // light it most, so the wedge work does not grow with the light count.
    Scene s = lightsScene(0);
    s.materials[2].emission = Color(1.0);
    for (int k = 0; k < 10; ++k) s.addPatch(square(-4.5 + 1.0 * k, 4.5, 4, 0.2, 0, false), 2);
    DiscontinuityOptions two;
    two.emittersPerFeature = 2;
    two.emitterShare = 0.0;
    DiscontinuityOptions all;
    all.emittersPerFeature = 0;
    const DiscontinuitySet a = computeDiscontinuities(s, all), b = computeDiscontinuities(s, two);
    EXPECT_LT(b.stats.wedgesBuilt, a.stats.wedgesBuilt);
    // Every traced (emitter, feature) pair is one of at most 2 per feature.
    const std::int64_t pairs = a.stats.featuresUnselected + a.stats.wedgesBuilt +
                               a.stats.wedgesCulled + a.stats.wedgesDegenerate;
    EXPECT_GT(b.stats.featuresUnselected, pairs / 2);
}

TEST(WedgeSelection, OneEmitterIsUnaffected) {
    const Scene s = lightsScene(0);
    DiscontinuityOptions all;
    all.emittersPerFeature = 0;
    const DiscontinuitySet a = computeDiscontinuities(s, all), b = computeDiscontinuities(s);
    EXPECT_TRUE(sameSegments(wedgeSegments(a, -1), wedgeSegments(b, -1)));
    EXPECT_EQ(b.stats.featuresUnselected, 0);
}
