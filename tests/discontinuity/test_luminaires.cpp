// Luminaires: the emitter facets of one material joined by shared edges (a
// tessellated sphere lamp) cast wedges from their outline only, one source
// for the whole lamp (discontinuity_impl.h, Luminaire).
#include <hrad/discontinuity/discontinuity.h>

#include <gtest/gtest.h>

#include "dm_checks.h"

#include <cmath>
#include <string>

using namespace hrad;
using namespace hrad::dm;

namespace {

std::string str(Vec3 v) {
    return "(" + std::to_string(v.x) + ", " + std::to_string(v.y) + ", " + std::to_string(v.z) + ")";
}

/// A lat-long sphere of `bands` latitude bands and `sectors` longitudes
/// (quads, triangles at the poles), counter-clockwise seen from outside.
/// Facet k gets material `materials[k % materials.size()]`.
void addSphere(Scene& s, Vec3 c, double r, int bands, int sectors, std::vector<int> materials) {
    auto at = [&](int i, int j) {
        const double th = kPi * i / bands, ph = 2.0 * kPi * j / sectors;
        return c + r * Vec3(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph),
                            std::cos(th));
    };
    int k = 0;
    for (int i = 0; i < bands; ++i)
        for (int j = 0; j < sectors; ++j) {
            const int m = materials[std::size_t(k++) % materials.size()];
            if (i == 0)
                s.addPatch({at(0, 0), at(1, j), at(1, j + 1)}, m);
            else if (i == bands - 1)
                s.addPatch({at(i, j), at(bands, 0), at(i, j + 1)}, m);
            else
                s.addPatch({at(i, j), at(i + 1, j), at(i + 1, j + 1), at(i, j + 1)}, m);
        }
}

/// The six faces of the box [lo, hi], outward.
void addBox(Scene& s, Vec3 lo, Vec3 hi, int m) {
    const Vec3 p[8] = {{lo.x, lo.y, lo.z}, {hi.x, lo.y, lo.z}, {hi.x, hi.y, lo.z},
                       {lo.x, hi.y, lo.z}, {lo.x, lo.y, hi.z}, {hi.x, lo.y, hi.z},
                       {hi.x, hi.y, hi.z}, {lo.x, hi.y, hi.z}};
    s.addPatch({p[0], p[3], p[2], p[1]}, m);  // bottom
    s.addPatch({p[4], p[5], p[6], p[7]}, m);  // top
    s.addPatch({p[0], p[1], p[5], p[4]}, m);
    s.addPatch({p[1], p[2], p[6], p[5]}, m);
    s.addPatch({p[2], p[3], p[7], p[6]}, m);
    s.addPatch({p[3], p[0], p[4], p[7]}, m);
}

constexpr Vec3 kLamp{0.3, 0.2, 4.0};
constexpr double kLampRadius = 0.5;
constexpr int kBands = 6, kSectors = 12;

/// Floor [-5, 5]^2 at z = 0, a box [-1, 1]^2 x [0, 1] standing on it, and a
/// sphere lamp above; `lampMaterials` 1 (one material) or 2 (two of equal
/// emission, alternating between facets: no two neighbours share one).
Scene lampOverBox(int lampMaterials) {
    Scene s;
    s.materials.push_back(Material{"white", Color(0.5), Color(0.0)});
    s.materials.push_back(Material{"lamp", Color(0.0), Color(1.0)});
    s.materials.push_back(Material{"lamp2", Color(0.0), Color(1.0)});
    s.addPatch(square(0, 0, 0, 5, 0, true), 0);
    addBox(s, Vec3(-1, -1, 0), Vec3(1, 1, 1), 0);
    // 12 sectors: alternating materials around a band, and an even band
    // count shifts them, so a facet's four neighbours have the other one.
    std::vector<int> m{1};
    if (lampMaterials == 2) {
        m.clear();
        for (int i = 0; i < kBands; ++i)
            for (int j = 0; j < kSectors; ++j) m.push_back(1 + (i + j) % 2);
    }
    addSphere(s, kLamp, kLampRadius, kBands, kSectors, m);
    return s;
}

struct Features {
    std::vector<std::pair<Vec3, Vec3>> edges;  ///< box edges
    std::vector<Vec3> vertices;                ///< box corners
};

Features boxFeatures() {
    Features f;
    const Vec3 lo(-1, -1, 0), hi(1, 1, 1);
    for (int i = 0; i < 8; ++i)
        f.vertices.emplace_back(i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z);
    for (int i = 0; i < 8; ++i)
        for (int b : {1, 2, 4})
            if (!(i & b)) f.edges.emplace_back(f.vertices[i], f.vertices[i | b]);
    return f;
}

/// The lamp's outline seen from y: its edges between a facet facing y and
/// one facing away.
std::vector<std::pair<Vec3, Vec3>> outline(const Scene& s, Vec3 y) {
    std::vector<std::pair<Vec3, Vec3>> out;
    std::vector<int> lamp;
    for (int p = 0; p < int(s.patches.size()); ++p)
        if (s.material(s.patches[p]).isEmitter()) lamp.push_back(p);
    auto faces = [&](int p) { return glm::dot(s.patches[p].normal(), y - s.patches[p].centroid) > 0; };
    auto same = [](Vec3 a, Vec3 b) { return glm::length(a - b) < 1e-9; };
    for (int p : lamp)
        for (int q : lamp) {
            if (!faces(p) || faces(q)) continue;
            const auto& a = s.patches[p].vertices;
            const auto& b = s.patches[q].vertices;
            for (std::size_t i = 0; i < a.size(); ++i) {
                const Vec3 u = a[i], v = a[(i + 1) % a.size()];
                for (std::size_t j = 0; j < b.size(); ++j)
                    if (same(u, b[(j + 1) % b.size()]) && same(v, b[j])) out.emplace_back(u, v);
            }
        }
    return out;
}

/// Is the D1/D2 segment `seg` on the floor a visual event of the lamp as a
/// whole? Seen from a point y of it, a corner of the lamp's outline lies in
/// one plane with the segment and a box edge (VE), or an outline edge lies
/// in one plane with the segment and a box corner (EV).
bool isOutlineEvent(const Scene& s, const Features& box, const DiscontinuitySegment& seg) {
    const Vec3 y = 0.5 * (seg.a3 + seg.b3);
    const auto rim = outline(s, y);
    const double tol = 1e-6;
    auto inPlane = [&](Vec3 x, Vec3 p, Vec3 q) {
        // the plane through the segment and x; is (p, q) in it?
        const Vec3 n = glm::normalize(glm::cross(seg.b3 - seg.a3, x - seg.a3));
        return std::abs(glm::dot(n, p - seg.a3)) < tol && std::abs(glm::dot(n, q - seg.a3)) < tol;
    };
    if (seg.kind == DiscontinuitySegment::VE) {
        for (const auto& [u, v] : rim)
            for (const auto& [p, q] : box.edges)
                if (inPlane(u, p, q)) return true;
    } else {
        for (const auto& [u, v] : rim)
            for (const Vec3& w : box.vertices)
                if (inPlane(w, u, v)) return true;
    }
    return false;
}

std::vector<DiscontinuitySegment> floorWedgeSegments(const DiscontinuitySet& set) {
    std::vector<DiscontinuitySegment> out;
    for (const auto& seg : set.perPatch[0])
        if (seg.order > 0) out.push_back(seg);
    return out;
}

}  // namespace

TEST(Luminaires, ASphereLampCastsItsBoxShadowFromItsOutline) {
    const Scene s = lampOverBox(1);
    const DiscontinuitySet set = computeDiscontinuities(s);
    EXPECT_EQ(set.stats.emitters, 1);  // one source, not 72 facets
    EXPECT_EQ(set.stats.luminaireFacets, kBands * kSectors);
    const auto segs = floorWedgeSegments(set);
    ASSERT_GT(segs.size(), 8u);
    const Features box = boxFeatures();
    for (const auto& seg : segs) EXPECT_TRUE(isOutlineEvent(s, box, seg)) << str(seg.a3) << " - " << str(seg.b3);
    // The box's shadow on the floor reaches beyond the box only on the side
    // away from the lamp, and no farther than the rays over the box's top
    // edges from the lowest point of the lamp's bounding sphere.
    const double lowest = kLamp.z - kLampRadius;
    for (const auto& seg : segs)
        for (const Vec3& y : {seg.a3, seg.b3}) {
            EXPECT_NEAR(y.z, 0.0, 1e-9);
            const double reach = 1.0 + (1.0 + kLampRadius + 0.4) / (lowest - 1.0);
            EXPECT_LE(std::max(std::abs(y.x), std::abs(y.y)), reach);
        }
    // The contacts of the box on the floor do not depend on the emitters.
    EXPECT_EQ(set.stats.segmentsByOrder[0], computeContacts(s).stats.segmentsByOrder[0]);
}

TEST(Luminaires, FacetsCastingAloneMakeEventsInsideTheOutline) {
    // The same lamp with two materials alternating: no two facets of one
    // material share an edge, so each facet is its own emitter and casts
    // wedges from its own edges, most of which lie inside the outline of
    // the lamp (no visual event of the lamp).
    const Scene s = lampOverBox(2);
    DiscontinuityOptions all;
    all.emittersPerFeature = 0;
    const DiscontinuitySet set = computeDiscontinuities(s, all);
    EXPECT_EQ(set.stats.emitters, kBands * kSectors);
    EXPECT_EQ(set.stats.luminaireFacets, 0);
    const Features box = boxFeatures();
    int inside = 0;
    const auto segs = floorWedgeSegments(set);
    for (const auto& seg : segs) inside += !isOutlineEvent(s, box, seg);
    EXPECT_GT(inside, int(segs.size()) / 4);
    // And the outline's events are among them: the lamp's own are a subset.
    const DiscontinuitySet lamp = computeDiscontinuities(lampOverBox(1));
    EXPECT_LT(floorWedgeSegments(lamp).size(), segs.size() - std::size_t(inside) + 1);
}

TEST(Luminaires, AFlatLampSplitInFourCastsTheWedgesOfTheWholeSquare) {
    // A square lamp as one patch, and as 2 x 2 quads of one material: the
    // inner edges and the centre cast nothing; the segments of the box's
    // shadow cover the same lines.
    auto scene = [](bool split) {
        Scene s;
        s.materials.push_back(Material{"white", Color(0.5), Color(0.0)});
        s.materials.push_back(Material{"lamp", Color(0.0), Color(1.0)});
        s.addPatch(square(0, 0, 0, 5, 0, true), 0);
        addBox(s, Vec3(-1, -1, 0), Vec3(1, 1, 1), 0);
        const double z = 4.0, h = 0.4, cx = 0.3, cy = 0.2;
        if (!split) {
            s.addPatch(square(cx, cy, z, h, 0, false), 1);
        } else {
            for (double dx : {-0.5, 0.5})
                for (double dy : {-0.5, 0.5}) s.addPatch(square(cx + dx * h, cy + dy * h, z, 0.5 * h, 0, false), 1);
        }
        return s;
    };
    const Scene one = scene(false), four = scene(true);
    const DiscontinuitySet a = computeDiscontinuities(one), b = computeDiscontinuities(four);
    EXPECT_EQ(b.stats.emitters, 1);
    EXPECT_EQ(b.stats.luminaireFacets, 4);
    const auto sa = floorWedgeSegments(a), sb = floorWedgeSegments(b);
    ASSERT_GT(sa.size(), 4u);
    // Every point of a segment of either lies on a segment of the other.
    auto covered = [](const std::vector<DiscontinuitySegment>& segs, Vec3 y) {
        for (const auto& t : segs) {
            const Vec3 d = t.b3 - t.a3;
            const double u = std::clamp(glm::dot(y - t.a3, d) / glm::dot(d, d), 0.0, 1.0);
            if (glm::length(t.a3 + u * d - y) < 1e-6) return true;
        }
        return false;
    };
    for (const auto& [from, to] : {std::pair{&sa, &sb}, std::pair{&sb, &sa}})
        for (const auto& seg : *from)
            for (double u : {0.0, 0.25, 0.5, 0.75, 1.0})
                EXPECT_TRUE(covered(*to, seg.a3 + u * (seg.b3 - seg.a3))) << str(seg.a3) << " - " << str(seg.b3);
}

namespace {

/// The plane of the visual event `seg` on the floor (through the segment
/// and a box edge, or a box corner and a lamp edge), as a unit normal, and
/// whether it touches the lamp: every lamp vertex on one side of it (the
/// extremal events, the outer edges of penumbra and umbra) rather than
/// cutting through it (the events of the penumbra's inside).
struct EventPlane {
    bool found = false;
    bool touchesLamp = false;
};

EventPlane eventPlane(const Scene& s, Vec3 lo, Vec3 hi, const DiscontinuitySegment& seg) {
    std::vector<Vec3> lamp, corners;
    for (const Patch& p : s.patches)
        if (s.material(p).isEmitter())
            for (const Vec3& v : p.vertices) lamp.push_back(v);
    for (int i = 0; i < 8; ++i)
        corners.emplace_back(i & 1 ? hi.x : lo.x, i & 2 ? hi.y : lo.y, i & 4 ? hi.z : lo.z);
    const double tol = 1e-6;
    EventPlane e;
    for (const Vec3& w : corners) {
        const Vec3 c = glm::cross(seg.b3 - seg.a3, w - seg.a3);
        if (glm::length(c) < 1e-9) continue;
        const Vec3 n = glm::normalize(c);
        int boxOn = 0, lampOn = 0, pos = 0, neg = 0;
        for (const Vec3& x : corners) boxOn += std::abs(glm::dot(n, x - w)) < tol;
        for (const Vec3& x : lamp) {
            const double d = glm::dot(n, x - w);
            lampOn += std::abs(d) < tol;
            pos += d > tol;
            neg += d < -tol;
        }
        if (lampOn == 0 || (boxOn < 2 && lampOn < 2)) continue;
        e.found = true;
        e.touchesLamp = pos == 0 || neg == 0;
        return e;
    }
    return e;
}

}  // namespace

TEST(Luminaires, PenumbraEventsCloserThanTheResolutionAreDropped) {
    // A slab just above the floor under the sphere lamp: the fan of D2
    // events inside each penumbra, one per outline corner or edge, lies
    // about a lamp edge (0.26) times the slab's height over the lamp's
    // (under 0.03) apart on the floor, below the resolution (1.4e-3 of the
    // diameter, 2 cm here): only the extremal events stay. Under the box of
    // lampOverBox the floor lies a third of the lamp's height beyond the
    // box's top and the fan is kept.
    auto slab = [] {
        Scene s;
        s.materials.push_back(Material{"white", Color(0.5), Color(0.0)});
        s.materials.push_back(Material{"lamp", Color(0.0), Color(1.0)});
        s.addPatch(square(0, 0, 0, 5, 0, true), 0);
        addBox(s, Vec3(-1, -1, 0.05), Vec3(1, 1, 0.1), 0);
        addSphere(s, kLamp, kLampRadius, kBands, kSectors, {1});
        return s;
    }();
    const DiscontinuitySet set = computeDiscontinuities(slab);
    int extremal = 0, inner = 0;
    for (const auto& seg : floorWedgeSegments(set)) {
        if (seg.order != 2) continue;
        const EventPlane e = eventPlane(slab, Vec3(-1, -1, 0.05), Vec3(1, 1, 0.1), seg);
        ASSERT_TRUE(e.found) << str(seg.a3) << " - " << str(seg.b3);
        (e.touchesLamp ? extremal : inner)++;
    }
    EXPECT_GE(extremal, 8) << "the slab's shadow keeps its outer penumbra and umbra";
    EXPECT_EQ(inner, 0);
    EXPECT_GT(set.stats.segmentsSkipped, 0);

    const Scene box = lampOverBox(1);
    const DiscontinuitySet far = computeDiscontinuities(box);
    int farExtremal = 0, farInner = 0;
    for (const auto& seg : floorWedgeSegments(far)) {
        if (seg.order != 2) continue;
        const EventPlane e = eventPlane(box, Vec3(-1, -1, 0), Vec3(1, 1, 1), seg);
        ASSERT_TRUE(e.found) << str(seg.a3) << " - " << str(seg.b3);
        (e.touchesLamp ? farExtremal : farInner)++;
    }
    EXPECT_GT(farExtremal, 0);
    EXPECT_GT(farInner, farExtremal) << "the fan inside the penumbra is resolved and kept";
}
