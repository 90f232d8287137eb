// Checks of a discontinuity mesh shared by the discontinuity tests: every
// segment is a union of mesh edges, no vertex lies inside another triangle's
// edge, and each patch's triangles cover exactly the patch.
#pragma once

#include <hrad/core/scene.h>
#include <hrad/discontinuity/discontinuity.h>
#include <hrad/discontinuity/dm_mesh.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

namespace hrad {

/// A square of half-size h at height z, rotated by `angle` about its centre
/// (cx, cy), counter-clockwise seen from +z when `up` (facing up), else
/// facing down.
inline std::vector<Vec3> square(double cx, double cy, double z, double h, double angle, bool up) {
    std::vector<Vec3> v;
    const double c = std::cos(angle), s = std::sin(angle);
    const double corners[4][2] = {{-h, -h}, {h, -h}, {h, h}, {-h, h}};
    for (const auto& k : corners)
        v.push_back({cx + c * k[0] - s * k[1], cy + s * k[0] + c * k[1], z});
    if (!up) std::reverse(v.begin(), v.end());
    return v;
}

/// A discontinuity segment from a to b (in the patch's frame) on patch p.
inline dm::DiscontinuitySegment segmentOn(const Scene& scene, int p, Vec2 a, Vec2 b) {
    dm::DiscontinuitySegment s;
    s.patch = p;
    s.a = a;
    s.b = b;
    s.a3 = scene.patches[p].frame.toWorld(a);
    s.b3 = scene.patches[p].frame.toWorld(b);
    return s;
}

inline double triangleArea(const dm::DisplayMesh& m, int t) {
    const auto& tri = m.triangles[t];
    return 0.5 * glm::length(glm::cross(m.vertices[tri[1]] - m.vertices[tri[0]],
                                        m.vertices[tri[2]] - m.vertices[tri[0]]));
}

/// All the conformity properties, with tolerance `tol` (absolute).
/// `samePatchTol` (default `tol`) is the T-vertex tolerance between triangles
/// of one patch: its constrained Delaunay triangulation has no T-vertex by
/// construction, but two features closer than a few `tol` legitimately make
/// a sliver whose apex lies within `tol` of its opposite edge; a much smaller
/// value still catches a vertex on an edge. A vertex of another patch inside
/// an edge counts only if this patch has no vertex at its place. `coverTol`
/// (default `tol`) is how far the mesh edges covering a segment may stray
/// from it.
inline void expectConforming(const Scene& scene, const dm::DiscontinuitySet& set,
                             const dm::DisplayMesh& m, double tol, bool checkTVertices = true,
                             double samePatchTol = -1.0, double coverTol = -1.0) {
    if (samePatchTol < 0.0) samePatchTol = tol;
    if (coverTol < 0.0) coverTol = tol;
    const int n = int(scene.patches.size());
    ASSERT_EQ(int(m.patchTriangleBegin.size()), n + 1);
    EXPECT_EQ(m.stats.patchesFailed, 0);
    std::vector<Bounds3> boxes(n);
    for (int p = 0; p < n; ++p) {
        const Patch& patch = scene.patches[p];
        double area = 0;
        for (int t = m.patchTriangleBegin[p]; t < m.patchTriangleBegin[p + 1]; ++t) {
            EXPECT_EQ(m.trianglePatch[t], p);
            const auto& tri = m.triangles[t];
            const Vec3 nrm = glm::cross(m.vertices[tri[1]] - m.vertices[tri[0]],
                                        m.vertices[tri[2]] - m.vertices[tri[0]]);
            EXPECT_GT(glm::dot(nrm, patch.frame.n), 0.0) << "triangle " << t << " of patch " << p;
            area += triangleArea(m, t);
        }
        EXPECT_NEAR(area, patch.area, 1e-9 * patch.area) << "patch " << p;
        for (int v = m.patchVertexBegin[p]; v < m.patchVertexBegin[p + 1]; ++v) {
            EXPECT_TRUE(isFinite(m.vertices[v]));
            EXPECT_NEAR(patch.frame.height(m.vertices[v]), 0.0, tol);
            boxes[p].extend(m.vertices[v]);
        }
        // Every segment is covered by collinear mesh edges of its patch.
        if (p < int(set.perPatch.size()))
            for (const auto& s : set.perPatch[p]) {
                const Vec3 d = s.b3 - s.a3;
                const double len = glm::length(d);
                std::vector<std::pair<double, double>> cover;
                for (int t = m.patchTriangleBegin[p]; t < m.patchTriangleBegin[p + 1]; ++t)
                    for (int e = 0; e < 3; ++e) {
                        const Vec3 u = m.vertices[m.triangles[t][e]];
                        const Vec3 w = m.vertices[m.triangles[t][(e + 1) % 3]];
                        auto off = [&](Vec3 x) {
                            return glm::length(glm::cross(x - s.a3, d)) / len;
                        };
                        if (off(u) > coverTol || off(w) > coverTol) continue;
                        double t0 = glm::dot(u - s.a3, d) / (len * len);
                        double t1 = glm::dot(w - s.a3, d) / (len * len);
                        if (t0 > t1) std::swap(t0, t1);
                        cover.emplace_back(std::max(t0, 0.0), std::min(t1, 1.0));
                    }
                std::sort(cover.begin(), cover.end());
                double reach = 0;
                for (const auto& [a, b] : cover)
                    if (a <= reach + coverTol / len) reach = std::max(reach, b);
                EXPECT_GE(reach, 1.0 - coverTol / len)
                    << "segment on patch " << p << " from (" << s.a3.x << ", " << s.a3.y << ", "
                    << s.a3.z << ") order " << s.order;
            }
    }
    if (!checkTVertices) return;
    // No vertex (of any patch) in the interior of a triangle edge.
    long tVertices = 0;
    for (int p = 0; p < n; ++p)
        for (int q = 0; q < n; ++q) {
            Bounds3 bp = boxes[p];
            bp.lo -= Vec3(tol);
            bp.hi += Vec3(tol);
            if (!bp.overlaps(boxes[q])) continue;
            for (int t = m.patchTriangleBegin[p]; t < m.patchTriangleBegin[p + 1]; ++t)
                for (int e = 0; e < 3; ++e) {
                    const Vec3 u = m.vertices[m.triangles[t][e]];
                    const Vec3 w = m.vertices[m.triangles[t][(e + 1) % 3]];
                    const Vec3 d = w - u;
                    const double l2 = glm::dot(d, d);
                    const double tv = p == q ? samePatchTol : tol;
                    for (int v = m.patchVertexBegin[q]; v < m.patchVertexBegin[q + 1]; ++v) {
                        const Vec3 x = m.vertices[v];
                        const double t01 = glm::dot(x - u, d) / l2;
                        if (t01 <= 0 || t01 >= 1) continue;
                        if (glm::length(x - u) <= tol || glm::length(x - w) <= tol) continue;
                        if (glm::length(x - (u + t01 * d)) > tv) continue;
                        // A vertex of p at the same place closes the crack
                        // (through a sliver of p next to the edge).
                        bool shared = false;
                        for (int y = m.patchVertexBegin[p];
                             y < m.patchVertexBegin[p + 1] && !shared; ++y)
                            shared = p != q && glm::length(m.vertices[y] - x) <= tol;
                        if (!shared && ++tVertices <= 5)
                            ADD_FAILURE() << "vertex " << v << " of patch " << q << " at (" << x.x
                                          << ", " << x.y << ", " << x.z << ") inside an edge of "
                                          << "patch " << p;
                    }
                }
        }
    EXPECT_EQ(tVertices, 0);
}

}  // namespace hrad
