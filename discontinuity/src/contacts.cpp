// D0 discontinuities: contacts (an edge of one polygon lying on another) and
// intersection lines of interpenetrating polygons (Heckbert 1992, section 3.1;
// Lischinski et al. 1992, section 3).
#include "discontinuity_impl.h"

#include <algorithm>
#include <cmath>

namespace hrad::dm {

namespace {

/// Append the part of the world-space segment (a3, b3), which lies in the
/// plane of `receiver`, that is inside the receiver polygon.
bool addClipped(const Scene& scene, int receiver, Vec3 a3, Vec3 b3, double tol,
                DiscontinuitySegment seg, std::vector<DiscontinuitySegment>& out,
                DiscontinuityStats& stats) {
    const Patch& r = scene.patches[receiver];
    Vec2 a = r.frame.toLocal(a3), b = r.frame.toLocal(b3);
    if (!clipToConvex2d(r.local, a, b, tol)) return false;
    if (glm::length(b - a) <= tol) {
        ++stats.segmentsSkipped;
        return false;
    }
    // Along the receiver's own boundary it is no discontinuity inside the
    // patch (walls meeting the floor at its edge).
    if (onPolygonBoundary2d(r.local, a, b, tol)) return false;
    seg.patch = receiver;
    seg.a = a;
    seg.b = b;
    seg.a3 = r.frame.toWorld(a);
    seg.b3 = r.frame.toWorld(b);
    seg.order = 0;
    seg.significance = kInf;
    out.push_back(seg);
    return true;
}

}  // namespace

void findContacts(const Scene& scene, const SceneTopology& topo, const PatchBvh& bvh, double tol,
                  std::vector<std::vector<DiscontinuitySegment>>& perPatch,
                  DiscontinuityStats& stats, ProgressReporter& report) {
    const int n = int(scene.patches.size());
    for (int i = 0; i < n; ++i) {
        if (i % 256 == 255) report.advance(256);
        const Patch& pi = scene.patches[i];
        Bounds3 box = bvh.patchBounds(i);
        box.lo -= Vec3(tol);
        box.hi += Vec3(tol);
        std::vector<int> contactEdges;  // welded edges already used on this receiver
        std::vector<int> others;
        stats.candidatesCulled += bvh.query(
            [&](const Bounds3& b) {
                return b.overlaps(box) && boxTouchesPlane(b, pi.frame.origin, pi.frame.n, tol);
            },
            [&](int j) {
                if (j != i) others.push_back(j);
            });
        std::sort(others.begin(), others.end());
        for (int j : others) {
            const Patch& pj = scene.patches[j];
            const std::size_t k = pj.vertices.size();
            std::vector<double> h(k);
            bool above = false, below = false, allOn = true;
            for (std::size_t m = 0; m < k; ++m) {
                h[m] = pi.frame.height(pj.vertices[m]);
                above |= h[m] > tol;
                below |= h[m] < -tol;
                allOn &= std::abs(h[m]) <= tol;
            }
            if (allOn) continue;  // coplanar neighbours share no interior discontinuity
            if (above && below) {
                // Interpenetration: the plane of i cuts j along one segment.
                const Vec3 dir = glm::cross(pi.frame.n, pj.frame.n);
                if (glm::length(dir) <= 1e-12) continue;
                double tmin = kInf, tmax = -kInf;
                Vec3 pmin(0.0), pmax(0.0);
                auto take = [&](Vec3 p) {
                    const double t = glm::dot(p, dir);
                    if (t < tmin) tmin = t, pmin = p;
                    if (t > tmax) tmax = t, pmax = p;
                };
                for (std::size_t m = 0; m < k; ++m) {
                    const std::size_t q = (m + 1) % k;
                    if (std::abs(h[m]) <= tol) take(pj.vertices[m]);
                    if ((h[m] > tol && h[q] < -tol) || (h[m] < -tol && h[q] > tol))
                        take(pj.vertices[m] +
                             (h[m] / (h[m] - h[q])) * (pj.vertices[q] - pj.vertices[m]));
                }
                if (!(tmax > tmin)) continue;
                DiscontinuitySegment seg;
                seg.kind = DiscontinuitySegment::Intersection;
                seg.featureB = j;
                addClipped(scene, i, pmin, pmax, tol, seg, perPatch[i], stats);
                continue;
            }
            // Contact: edges of j lying in the plane of i.
            for (std::size_t m = 0; m < k; ++m) {
                const std::size_t q = (m + 1) % k;
                if (std::abs(h[m]) > tol || std::abs(h[q]) > tol) continue;
                const int edge = topo.patchEdge[j][m];
                if (std::find(contactEdges.begin(), contactEdges.end(), edge) != contactEdges.end())
                    continue;
                DiscontinuitySegment seg;
                seg.kind = DiscontinuitySegment::Contact;
                seg.featureA = edge;
                if (addClipped(scene, i, pj.vertices[m], pj.vertices[q], tol, seg, perPatch[i],
                               stats))
                    contactEdges.push_back(edge);
            }
        }
    }
    report.advance(std::uint64_t(n % 256));
}

}  // namespace hrad::dm
