// A wedge is traced onto the polygons that reach into its pencil of lines,
// and only the traces that some line sees first enter the visibility sweep
// (DiscontinuityOptions::exhaustiveTrace turns both off): the segments are
// those of the brute-force trace, bit for bit, and the work per wedge grows
// no faster than the room's side.
#include <hrad/core/builtin_scenes.h>
#include <hrad/core/scene_file.h>
#include <hrad/discontinuity/discontinuity.h>

#include <gtest/gtest.h>

#include <cstring>
#include <string>

using namespace hrad;
using namespace hrad::dm;

namespace {

bool same(const DiscontinuitySegment& a, const DiscontinuitySegment& b) {
    return std::memcmp(&a.a3, &b.a3, sizeof(Vec3)) == 0 &&
           std::memcmp(&a.b3, &b.b3, sizeof(Vec3)) == 0 &&
           std::memcmp(&a.a, &b.a, sizeof(Vec2)) == 0 &&
           std::memcmp(&a.b, &b.b, sizeof(Vec2)) == 0 && a.patch == b.patch &&
           a.order == b.order && a.emitter == b.emitter && a.occluder == b.occluder &&
           a.featureA == b.featureA && a.featureB == b.featureB && a.keyA == b.keyA &&
           a.keyB == b.keyB && a.kind == b.kind;
}

/// The culled and the exhaustive trace of `scene` give the same segments in
/// the same order on every patch, and the culled one did less work.
void expectSameAsExhaustive(const Scene& scene) {
    DiscontinuityOptions brute;
    brute.exhaustiveTrace = true;
    const DiscontinuitySet ref = computeDiscontinuities(scene, brute);
    const DiscontinuitySet got = computeDiscontinuities(scene);
    ASSERT_EQ(got.perPatch.size(), ref.perPatch.size());
    ASSERT_GT(ref.stats.segmentsByOrder[1] + ref.stats.segmentsByOrder[2], 100);
    for (std::size_t p = 0; p < ref.perPatch.size(); ++p) {
        ASSERT_EQ(got.perPatch[p].size(), ref.perPatch[p].size()) << "patch " << p;
        for (std::size_t i = 0; i < ref.perPatch[p].size(); ++i)
            ASSERT_TRUE(same(got.perPatch[p][i], ref.perPatch[p][i]))
                << "patch " << p << " segment " << i;
    }
    EXPECT_EQ(got.stats.wedgesBuilt, ref.stats.wedgesBuilt);
    EXPECT_EQ(got.stats.wedgesEmpty, ref.stats.wedgesEmpty);
    EXPECT_EQ(ref.stats.tracesHidden, 0);
    EXPECT_GT(got.stats.tracesHidden, 0);
    // A polygon left out by the cone test has no part in the pencil: the
    // traces beyond the features are those of the exhaustive trace.
    EXPECT_EQ(got.stats.tracesSwept + got.stats.tracesHidden, ref.stats.tracesSwept);
    EXPECT_LT(got.stats.candidatesTested, ref.stats.candidatesTested);
}

double perWedge(std::int64_t n, const DiscontinuitySet& set) {
    return double(n) / double(set.stats.wedgesBuilt);
}

}  // namespace

TEST(WedgeCulling, RoomOfBoxesGivesTheSegmentsOfTheExhaustiveTrace) {
    expectSameAsExhaustive(builtinScene("room-boxes-150"));
}

TEST(WedgeCulling, FurnishedRoomGivesTheSegmentsOfTheExhaustiveTrace) {
    // Thin legs, tilted chairs, a leaning panel and an interpenetrating pair
    // (traces that cross in the wedge plane).
    expectSameAsExhaustive(
        loadSceneSource(std::string(HRAD_SCENES) + "/furnished_room.obj").scene);
}

TEST(WedgeCulling, WorkPerWedgeGrowsAtMostAsTheRoomsSide) {
    // room-boxes-K is a grid of K boxes: 16 times the boxes make the room 4
    // times as wide. A wedge's lines run at most across the room, so the
    // polygons reaching into its pencil grow at most 4 times; the traces a
    // line sees first (the nearest box faces and the floor) hardly grow.
    const DiscontinuitySet small = computeDiscontinuities(builtinScene("room-boxes-64"));
    const DiscontinuitySet large = computeDiscontinuities(builtinScene("room-boxes-1024"));
    const double tested = perWedge(large.stats.candidatesTested, large) /
                          perWedge(small.stats.candidatesTested, small);
    const double swept =
        perWedge(large.stats.tracesSwept, large) / perWedge(small.stats.tracesSwept, small);
    EXPECT_LE(tested, 4.0);
    EXPECT_LE(swept, 4.0);
}
