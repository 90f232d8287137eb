// The display mesh refined by gathered values (adaptive_display.h): a linear
// field needs no vertex and is interpolated exactly, a peaked one is
// refined until its midpoints meet the tolerance, a jump at a contact line
// is never interpolated across, the vertex budget holds, and the mesh is
// the same whatever the batches.
#include <hrad/discontinuity/adaptive_display.h>

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <set>

using namespace hrad;
using namespace hrad::dm;

namespace {

using Field = std::function<double(Vec3)>;

/// The unit square in z = 0 as n x n cells of two triangles each, one patch.
ContactSplitMesh squareMesh(int n) {
    ContactSplitMesh m;
    for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) {
            const Vec3 x(double(i) / n, double(j) / n, 0.0);
            m.vertices.push_back(x);
            m.vertexPatch.push_back(0);
            m.gather.push_back({0, x});
        }
    for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
            const int a = j * (n + 1) + i, b = a + 1, c = a + n + 2, d = a + n + 1;
            m.triangles.push_back({a, b, c});
            m.triangles.push_back({a, c, d});
        }
    return m;
}

std::vector<DisplayValue> valuesAt(const ContactSplitMesh& m, const Field& f) {
    std::vector<DisplayValue> v;
    for (const GatherPoint& g : m.gather) v.push_back({Color(f(g.x)), Color(0.0)});
    return v;
}

/// The field at the midpoints' gather points; counts the calls.
MidpointValues byField(const Field& f, int* calls = nullptr) {
    return [f, calls](std::span<const EdgeMidpoint> mids, std::span<const DisplayValue>,
                      std::span<DisplayValue> out) {
        if (calls) ++*calls;
        for (std::size_t i = 0; i < mids.size(); ++i) out[i] = {Color(f(mids[i].g.x)), Color(0.0)};
    };
}

/// The mesh's linear interpolation at x (z = 0), or NaN outside every
/// triangle.
double interpolate(const ContactSplitMesh& m, const std::vector<DisplayValue>& v, Vec3 x) {
    for (const auto& t : m.triangles) {
        const Vec3 a = m.vertices[t[0]], b = m.vertices[t[1]], c = m.vertices[t[2]];
        const double det = (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
        const double u = ((x.x - a.x) * (c.y - a.y) - (c.x - a.x) * (x.y - a.y)) / det;
        const double w = ((b.x - a.x) * (x.y - a.y) - (x.x - a.x) * (b.y - a.y)) / det;
        if (u < -1e-12 || w < -1e-12 || u + w > 1.0 + 1e-12) continue;
        return (1.0 - u - w) * v[t[0]].radiosity.x + u * v[t[1]].radiosity.x +
               w * v[t[2]].radiosity.x;
    }
    return std::nan("");
}

double signedArea(const ContactSplitMesh& m, const std::array<int, 3>& t) {
    const Vec3 a = m.vertices[t[0]], b = m.vertices[t[1]], c = m.vertices[t[2]];
    return 0.5 * ((b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y));
}

}  // namespace

TEST(AdaptiveDisplay, LinearFieldNeedsNoVertexAndIsInterpolatedExactly) {
    const Field f = [](Vec3 x) { return 0.3 + 0.5 * x.x - 0.2 * x.y; };
    ContactSplitMesh m = squareMesh(3);
    std::vector<DisplayValue> v = valuesAt(m, f);
    const std::size_t nv = m.vertices.size();
    AdaptiveDisplayOptions o;
    o.tolerance = 1e-6;
    const AdaptiveDisplayStats s = refineDisplayByValues(m, v, o, byField(f));
    EXPECT_EQ(s.edgesSplit, 0);
    EXPECT_EQ(m.vertices.size(), nv);
    EXPECT_GT(s.midpointsTested, 0);
    for (int i = 0; i < 50; ++i) {
        const Vec3 x(0.013 + 0.0197 * i, 0.97 - 0.0191 * i, 0.0);
        EXPECT_NEAR(interpolate(m, v, x), f(x), 1e-12) << x.x << ' ' << x.y;
    }
}

TEST(AdaptiveDisplay, PeakedFieldIsRefinedUntilMidpointsMeetTheTolerance) {
    // A narrow bright spot: the coarse mesh misses it by far.
    const Field f = [](Vec3 x) {
        const Vec3 d = x - Vec3(0.37, 0.61, 0.0);
        return 0.2 + std::exp(-glm::dot(d, d) / 0.01);
    };
    ContactSplitMesh m = squareMesh(2);
    std::vector<DisplayValue> v = valuesAt(m, f);
    AdaptiveDisplayOptions o;
    o.tolerance = 0.02;
    o.maxRounds = 30;
    o.minEdge = 1e-3;
    const AdaptiveDisplayStats s = refineDisplayByValues(m, v, o, byField(f));
    EXPECT_GT(s.edgesSplit, 10);
    EXPECT_LT(s.rounds, 30);
    ASSERT_EQ(v.size(), m.vertices.size());
    // Every vertex holds the field; every triangle keeps its orientation and
    // the area is the square's.
    for (std::size_t i = 0; i < m.vertices.size(); ++i)
        EXPECT_DOUBLE_EQ(v[i].radiosity.x, f(m.gather[i].x));
    double area = 0.0;
    for (const auto& t : m.triangles) {
        EXPECT_GT(signedArea(m, t), 0.0);
        area += signedArea(m, t);
    }
    EXPECT_NEAR(area, 1.0, 1e-12);
    // Every edge left meets the criterion at its midpoint (or is too short).
    double mean = 0.0;
    for (const DisplayValue& d : valuesAt(squareMesh(2), f)) mean += d.radiosity.x;
    const double floor = o.floorFraction * mean / 9.0;
    for (const auto& t : m.triangles)
        for (int c = 0; c < 3; ++c) {
            const Vec3 a = m.vertices[t[c]], b = m.vertices[t[(c + 1) % 3]];
            if (glm::length(a - b) <= o.minEdge) continue;
            EXPECT_FALSE(interpolationErrorExceeds(Color(f(a)), Color(f(b)),
                                                   Color(f(0.5 * (a + b))), o.tolerance, floor));
        }
    // The peak is shown to within a few per cent, the coarse mesh's error
    // was most of the peak.
    const Vec3 peak(0.37, 0.61, 0.0);
    EXPECT_NEAR(interpolate(m, v, peak), f(peak), 0.05 * f(peak));
    const ContactSplitMesh coarse = squareMesh(2);
    EXPECT_GT(std::abs(interpolate(coarse, valuesAt(coarse, f), peak) - f(peak)), 0.5);
}

TEST(AdaptiveDisplay, NeverInterpolatesAcrossAContactLine) {
    // Two halves of the square with their own copies of the vertices on the
    // line x = 0.5 (as splitAtContacts makes them: gather points nudged into
    // each side), under a field that jumps there and varies on both sides.
    const Field f = [](Vec3 x) {
        return x.x < 0.5 ? 0.1 + 2.0 * x.y * x.y : 1.0 + std::sin(6.0 * x.y);
    };
    ContactSplitMesh m;
    auto add = [&](double x, double y, double side) {
        m.vertices.push_back({x, y, 0.0});
        m.vertexPatch.push_back(0);
        m.gather.push_back({0, Vec3(x + side, y, 0.0)});
        return int(m.vertices.size()) - 1;
    };
    const int a = add(0, 0, 1e-4), b = add(0.5, 0, -1e-4), c = add(0.5, 1, -1e-4),
              d = add(0, 1, 1e-4);
    const int e = add(0.5, 0, 1e-4), g = add(1, 0, -1e-4), h = add(1, 1, -1e-4),
              k = add(0.5, 1, 1e-4);
    m.triangles = {{a, b, c}, {a, c, d}, {e, g, h}, {e, h, k}};
    std::vector<DisplayValue> v = valuesAt(m, f);
    AdaptiveDisplayOptions o;
    o.tolerance = 0.01;
    o.maxRounds = 12;
    o.minEdge = 1e-3;
    const AdaptiveDisplayStats s = refineDisplayByValues(m, v, o, byField(f));
    EXPECT_GT(s.edgesSplit, 0);
    // Each triangle lies on one side: its vertices' gather points do, and so
    // do its values.
    for (const auto& t : m.triangles) {
        const bool left = m.gather[t[0]].x.x < 0.5;
        for (int q = 0; q < 3; ++q) {
            EXPECT_EQ(m.gather[t[q]].x.x < 0.5, left);
            EXPECT_GE(m.vertices[t[q]].x, left ? 0.0 : 0.5);
            EXPECT_LE(m.vertices[t[q]].x, left ? 0.5 : 1.0);
        }
    }
    // Just left of the line the left field, just right the right one.
    for (const double y : {0.1, 0.45, 0.8}) {
        EXPECT_NEAR(interpolate(m, v, Vec3(0.4999, y, 0)), f(Vec3(0.4999, y, 0)), 0.05);
        EXPECT_NEAR(interpolate(m, v, Vec3(0.5001, y, 0)), f(Vec3(0.5001, y, 0)), 0.1);
    }
}

TEST(AdaptiveDisplay, VertexBudgetHoldsAndBatchesDoNotChangeTheMesh) {
    const Field f = [](Vec3 x) {
        return 0.1 + std::abs(std::sin(9.0 * x.x) * std::cos(7.0 * x.y));
    };
    AdaptiveDisplayOptions o;
    o.tolerance = 0.001;
    o.maxVertices = 400;
    ContactSplitMesh m = squareMesh(4);
    std::vector<DisplayValue> v = valuesAt(m, f);
    const AdaptiveDisplayStats s = refineDisplayByValues(m, v, o, byField(f));
    // The budget stops the rounds; a round's closure may add a few more.
    EXPECT_GE(s.vertices, 300);
    EXPECT_LE(double(s.vertices), 1.25 * double(o.maxVertices));
    // The same refinement when every midpoint is asked alone.
    ContactSplitMesh m1 = squareMesh(4);
    std::vector<DisplayValue> v1 = valuesAt(m1, f);
    const MidpointValues one = [&](std::span<const EdgeMidpoint> mids,
                                   std::span<const DisplayValue> at, std::span<DisplayValue> out) {
        for (std::size_t i = 0; i < mids.size(); ++i)
            byField(f)(mids.subspan(i, 1), at, out.subspan(i, 1));
    };
    refineDisplayByValues(m1, v1, o, one);
    EXPECT_EQ(m.triangles, m1.triangles);
    ASSERT_EQ(m.vertices.size(), m1.vertices.size());
    for (std::size_t i = 0; i < m.vertices.size(); ++i) {
        EXPECT_EQ(m.vertices[i], m1.vertices[i]);
        EXPECT_EQ(v[i].radiosity, v1[i].radiosity);
    }
}
