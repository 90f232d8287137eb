// The one welder and the one point-on-edge search of the code base: what
// welds, what stays apart, and which points lie inside which edges.
#include <hrad/core/sampling.h>
#include <hrad/core/vertex_weld.h>

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace hrad;

TEST(VertexWelder, PointsWithinTheToleranceWeldToTheFirstOne) {
    VertexWelder w(1e-6);
    EXPECT_EQ(w.weld({1, 2, 3}), 0u);
    EXPECT_EQ(w.weld({2, 2, 3}), 1u);
    EXPECT_EQ(w.weld({1 + 0.9e-6, 2, 3}), 0u);
    // Euclidean, not the max norm: 0.8e-6 along each axis is 1.39e-6 away.
    EXPECT_EQ(w.weld({1 + 0.8e-6, 2 + 0.8e-6, 3 + 0.8e-6}), 2u);
    ASSERT_EQ(w.size(), 3u);
    EXPECT_EQ(w.points()[0], Vec3(1, 2, 3)) << "the first occurrence keeps its position";
}

TEST(VertexWelder, GroupsNeverWeld) {
    VertexWelder w(1e-6);
    EXPECT_EQ(w.weld({0, 0, 0}, 0), 0u);
    EXPECT_EQ(w.weld({0, 0, 0}, 1), 1u);
    EXPECT_EQ(w.weld({0, 0, 0}, 0), 0u);
    EXPECT_EQ(w.weld({0, 0, 0}, 1), 1u);
    EXPECT_EQ(w.groups(), (std::vector<int>{0, 1}));
}

TEST(VertexWelder, NeighboursAcrossCellBoundariesAndFarFromTheOrigin) {
    // Points straddling the grid's cell boundaries weld whatever side they
    // fall on, also at coordinates 1e6 times the tolerance's cell.
    const double tol = 1e-3;
    const Vec3 origin(1e3, -2e3, 5e2);
    VertexWelder w(tol, origin);
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int i = 0; i < 200; ++i) {
        const Vec3 c = origin + Vec3(4.0 * tol * std::round(50 * u(rng)),
                                     4.0 * tol * std::round(50 * u(rng)), 4.0 * tol * i);
        const std::uint32_t id = w.weld(c);
        const Vec3 jitter = 0.49 * tol * glm::normalize(Vec3(u(rng), u(rng), u(rng)));
        EXPECT_EQ(w.weld(c + jitter), id);
        EXPECT_EQ(w.weld(c - jitter), id);
    }
    EXPECT_EQ(w.size(), 200u);
}

TEST(VertexWelder, ZeroToleranceWeldsExactCopiesOnly) {
    VertexWelder w(0.0);
    EXPECT_EQ(w.weld({0.5, 0.5, 0.5}), 0u);
    EXPECT_EQ(w.weld({0.5, 0.5, 0.5}), 0u);
    EXPECT_EQ(w.weld({0.5, 0.5, std::nextafter(0.5, 1.0)}), 1u);
}

TEST(PointsOnEdges, FindsInteriorPointsSortedAlongEachEdge) {
    // Edge 0: (0,0,0)-(4,0,0) with points at x = 3, 1 and one just off the
    // line; edge 1: (0,1,0)-(0,3,0) with its own ends only.
    const double tol = 1e-6;
    const std::vector<Vec3> pts = {{0, 0, 0}, {4, 0, 0},      {3, 0, 0},
                                   {1, 0, 0}, {2, 2e-6, 0},   {0, 1, 0},
                                   {0, 3, 0}, {0.5e-6, 0, 0}, {2, 0.5e-6, 1e-7}};
    const std::vector<int> group(pts.size(), 0);
    const std::vector<std::uint32_t> ea = {0, 5}, eb = {1, 6};
    const auto hits = findPointsOnEdges(pts, group, ea, eb, Vec3(0.0), tol);
    ASSERT_EQ(hits.size(), 3u) << "x = 1, 2 (within tol of the line), 3; not the point at an end";
    EXPECT_EQ(hits[0].point, 3u);
    EXPECT_EQ(hits[1].point, 8u);
    EXPECT_EQ(hits[2].point, 2u);
    for (const PointOnEdge& h : hits) {
        EXPECT_EQ(h.edge, 0u);
        EXPECT_NEAR(h.t, pts[h.point].x / 4.0, 1e-12);
    }
}

TEST(PointsOnEdges, AgreesWithTheBruteForceSearchAcrossEdgeLengths) {
    // Edges from 1e-3 to 10 long (many grid levels), points on and near them.
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const double tol = 1e-5;
    std::vector<Vec3> pts;
    std::vector<std::uint32_t> ea, eb;
    for (int i = 0; i < 300; ++i) {
        const Vec3 a(10 * u(rng), 10 * u(rng), 10 * u(rng));
        const Vec3 dir = glm::normalize(Vec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5));
        const Vec3 b = a + std::pow(10.0, -3.0 + 4.0 * u(rng)) * dir;
        ea.push_back(std::uint32_t(pts.size()));
        pts.push_back(a);
        eb.push_back(std::uint32_t(pts.size()));
        pts.push_back(b);
        for (int k = 0; k < 3; ++k) {              // on the edge, off it by 0.5 tol, by 2 tol
            const double t = 0.05 + 0.9 * u(rng);  // > tol from the ends
            const Vec3 side = glm::normalize(glm::cross(dir, Vec3(0.3, 0.7, 0.1)));
            pts.push_back(a + t * (b - a) + (k == 0 ? 0.0 : k == 1 ? 0.5 * tol : 2.0 * tol) * side);
        }
    }
    const std::vector<int> group(pts.size(), 0);
    const auto hits = findPointsOnEdges(pts, group, ea, eb, Vec3(0.0), tol);
    std::size_t expected = 0;
    for (std::size_t e = 0; e < ea.size(); ++e)
        for (std::uint32_t v = 0; v < pts.size(); ++v) {
            if (v == ea[e] || v == eb[e]) continue;
            const Vec3 a = pts[ea[e]], d = pts[eb[e]] - a;
            const double t = glm::dot(pts[v] - a, d) / glm::dot(d, d);
            const double len = glm::length(d);
            if (t * len <= tol || (1 - t) * len <= tol) continue;
            if (glm::length(a + t * d - pts[v]) <= tol) ++expected;
        }
    EXPECT_EQ(hits.size(), expected);
    EXPECT_GE(expected, 600u) << "two of the three points of each edge lie on it";
}

TEST(PointsOnEdges, OnlyWithinTheEdgesGroup) {
    const std::vector<Vec3> pts = {{0, 0, 0}, {2, 0, 0}, {1, 0, 0}};
    const std::vector<std::uint32_t> ea = {0}, eb = {1};
    EXPECT_EQ(findPointsOnEdges(pts, {0, 0, 0}, ea, eb, Vec3(0.0), 1e-9).size(), 1u);
    EXPECT_EQ(findPointsOnEdges(pts, {0, 0, 1}, ea, eb, Vec3(0.0), 1e-9).size(), 0u);
}
