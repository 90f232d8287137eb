// The one CGAL translation unit: per-patch constrained Delaunay triangulation
// of the discontinuity segments (Lischinski et al. 1992, section 4), exact
// predicates and constructions, so that crossings need no tolerance.
#include <hrad/discontinuity/dm_mesh.h>

#include "topology.h"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Constrained_triangulation_plus_2.h>
#include <CGAL/Delaunay_mesh_face_base_2.h>
#include <CGAL/Delaunay_mesh_size_criteria_2.h>
#include <CGAL/Delaunay_mesh_vertex_base_2.h>
#include <CGAL/Delaunay_mesher_2.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Mesh_2/Clusters.h>
#include <CGAL/Mesh_2/Refine_edges_visitor.h>
#include <CGAL/Mesh_2/Refine_edges_with_clusters.h>
#include <CGAL/Mesh_2/Refine_faces.h>

#include <hrad/core/error.h>
#include <hrad/core/log.h>
#include <hrad/core/segment_distance.h>

#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <map>
#include <memory>
#include <queue>
#include <unordered_map>

namespace hrad::dm {

namespace {

// Phase A, exact: the constraints go into a Constrained_triangulation_plus_2
// with exact constructions, which computes every crossing exactly.
// Its vertices and faces carry time stamps (the bases of Delaunay_mesh_2
// do), so that handles compare by creation order, not by heap address: the
// constraint hierarchy orders its maps by vertex handle, and with addresses
// the mesh differed from run to run with the heap's layout.
using EK = CGAL::Exact_predicates_exact_constructions_kernel;
using ETds = CGAL::Triangulation_data_structure_2<CGAL::Delaunay_mesh_vertex_base_2<EK>,
                                                  CGAL::Delaunay_mesh_face_base_2<EK>>;
using ECDT = CGAL::Constrained_triangulation_plus_2<
    CGAL::Constrained_Delaunay_triangulation_2<EK, ETds, CGAL::Exact_intersections_tag>>;
// Phase B, doubles: the noded result (no crossings left) is rebuilt over exact
// predicates with double points for Delaunay refinement and conformity
// insertion. Refining over lazy exact numbers would chain constructions on
// constructions and get very slow.
using IK = CGAL::Exact_predicates_inexact_constructions_kernel;
using Vb = CGAL::Delaunay_mesh_vertex_base_2<IK>;
using Fb = CGAL::Delaunay_mesh_face_base_2<IK>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using BaseCDT = CGAL::Constrained_Delaunay_triangulation_2<IK, Tds, CGAL::Exact_predicates_tag>;
/// The triangulation refined, carrying the shortest constrained edge that
/// refinement splits (see FlooredGabriel).
struct CDT : BaseCDT {
    double minSquaredEdge = 0.0;
};
using SizeCriteria = CGAL::Delaunay_mesh_size_criteria_2<CDT>;

/// CGAL's size and shape criteria, except that a face whose longest edge is
/// below `floor` times the size bound is not refined for its shape. Ruppert's
/// refinement (and CGAL's) ends only where the input has no small features:
/// discontinuity segments meeting at small angles or passing within a
/// rounding error of each other's ends make every triangle near them skinny
/// at every scale, and the refinement fills them with points down to the
/// tolerance (the floor of the classic corridor scene: 107k vertices from 100
/// of its segments, and no end with all 669). Below the floor each circumcentre
/// inserted lies at least `floor` times the size bound from every vertex
/// (the circumcircle is empty), so the number of points is bounded by the
/// patch area over that squared (Shewchuk 2002 discusses such size floors for
/// inputs with small angles).
class Criteria : public SizeCriteria {
  public:
    Criteria(double shapeBound, double size, double floor)
        : SizeCriteria(shapeBound, size), floor_(floor) {}

    class Is_bad : public SizeCriteria::Is_bad {
      public:
        Is_bad(const SizeCriteria::Is_bad& base, double floor)
            : SizeCriteria::Is_bad(base), sqFloor_(floor * floor) {}
        CGAL::Mesh_2::Face_badness operator()(const SizeCriteria::Quality q) const {
            // q.size() is the longest edge squared over the size bound squared.
            if (q.size() > 1) return CGAL::Mesh_2::IMPERATIVELY_BAD;
            if (q.size() >= sqFloor_ && q.sine() < this->B) return CGAL::Mesh_2::BAD;
            return CGAL::Mesh_2::NOT_BAD;
        }
        CGAL::Mesh_2::Face_badness operator()(const CDT::Face_handle& f,
                                              SizeCriteria::Quality& q) const {
            SizeCriteria::Is_bad::operator()(f, q);
            return (*this)(q);
        }

      private:
        double sqFloor_;
    };
    Is_bad is_bad_object() const { return Is_bad(SizeCriteria::is_bad_object(), floor_); }

  private:
    double floor_;
};

/// CGAL's Gabriel conformity for the constrained edges (Ruppert 1995: an edge
/// is split while a vertex or a candidate circumcentre lies in its diametral
/// circle), except that an edge shorter than the triangulation's
/// minSquaredEdge is not split. Near-parallel segments a rounding error apart
/// otherwise split each other down to that distance: the midpoint of one
/// encroaches the other, whose midpoint encroaches the first, and so on. A
/// candidate point in the circle of such a short edge is still refused (its
/// face is tried again later) when it lies across the edge, outside the
/// cavity being retriangulated, so that no point lands beyond a constraint.
struct FlooredGabriel : CGAL::Mesh_2::Is_locally_conforming_Gabriel<CDT> {
    using Base = CGAL::Mesh_2::Is_locally_conforming_Gabriel<CDT>;
    using Vertex_handle = CDT::Vertex_handle;
    using Face_handle = CDT::Face_handle;

    static bool isShort(const CDT& tr, const Vertex_handle& a, const Vertex_handle& b) {
        return CGAL::to_double(CGAL::squared_distance(a->point(), b->point())) < tr.minSquaredEdge;
    }
    bool operator()(const CDT& tr, const Face_handle& f, int i) const {
        return isShort(tr, f->vertex(tr.cw(i)), f->vertex(tr.ccw(i))) || Base::operator()(tr, f, i);
    }
    bool operator()(const CDT& tr, const Vertex_handle& a, const Vertex_handle& b) const {
        return isShort(tr, a, b) || Base::operator()(tr, a, b);
    }
    /// (f, i) is an edge of the boundary of the cavity of p, seen from the
    /// face outside it (CGAL's get_conflicts_and_boundary).
    bool operator()(const CDT& tr, const Face_handle& f, int i, const Point& p) const {
        const Vertex_handle a = f->vertex(tr.cw(i)), b = f->vertex(tr.ccw(i));
        if (Base::operator()(tr, a, b, p)) return true;
        if (!isShort(tr, a, b)) return false;
        const Vertex_handle inner = tr.tds().mirror_vertex(f, i);
        if (tr.is_infinite(inner)) return false;
        const auto side = CGAL::orientation(a->point(), b->point(), p);
        return side != CGAL::COLLINEAR &&
               side == CGAL::orientation(a->point(), b->point(), inner->point());
    }
    bool operator()(const CDT& tr, const Vertex_handle& a, const Vertex_handle& b,
                    const Point& p) const {
        return isShort(tr, a, b) || Base::operator()(tr, a, b, p);
    }
};

/// CGAL::refine_Delaunay_mesh_2 (Delaunay_mesher_2: edges with clusters,
/// then faces) over the whole constrained region, with FlooredGabriel for
/// the edges.
void refineDelaunayMesh(CDT& tr, const Criteria& criteria) {
    using Edges = CGAL::Mesh_2::Refine_edges_with_clusters<CDT, FlooredGabriel>;
    using Faces = CGAL::Mesh_2::Refine_faces<CDT, Criteria, Edges>;
    // The domain: every face not reachable from the infinite face without
    // crossing a constraint (Delaunay_mesher_2::mark_convex_hull).
    for (auto f = tr.all_faces_begin(); f != tr.all_faces_end(); ++f) f->set_in_domain(true);
    std::queue<CDT::Face_handle> queue;
    tr.infinite_face()->set_in_domain(false);
    queue.push(tr.infinite_face());
    while (!queue.empty()) {
        const auto f = queue.front();
        queue.pop();
        for (int i = 0; i < 3; ++i) {
            const auto g = f->neighbor(i);
            if (!f->is_constrained(i) && g->is_in_domain()) {
                g->set_in_domain(false);
                queue.push(g);
            }
        }
    }
    Criteria crit = criteria;
    CGAL::Null_mesher_level nullLevel;
    CGAL::Null_mesh_visitor nullVisitor;
    CGAL::Mesh_2::Clusters<CDT> clusters(tr);
    Edges edges(tr, clusters, nullLevel);
    Faces faces(tr, crit, edges);
    CGAL::Mesh_2::Refine_edges_visitor_from_faces<Faces> visitor(faces, edges, nullVisitor);
    clusters.create_clusters();
    edges.scan_triangulation();
    faces.scan_triangulation();
    faces.refine(visitor);
}
using Point = IK::Point_2;

template <class P>
Vec2 toVec(const P& p) {
    return {CGAL::to_double(p.x()), CGAL::to_double(p.y())};
}

/// Points in buckets of a uniform grid: the points within `cell` of x lie in
/// the 3 x 3 cells around x's own.
class PointGrid {
  public:
    explicit PointGrid(double cell) : cell_(cell) {}
    double cell() const { return cell_; }
    void insert(int id, Vec2 x) { cells_[key(x, 0, 0)].push_back(id); }
    /// Calls f(id) for every point in the 3 x 3 cells around x.
    template <class F>
    void forNear(Vec2 x, F&& f) const {
        for (int di = -1; di <= 1; ++di)
            for (int dj = -1; dj <= 1; ++dj) {
                const auto it = cells_.find(key(x, di, dj));
                if (it != cells_.end())
                    for (const int id : it->second) f(id);
            }
    }

  private:
    std::uint64_t key(Vec2 x, int di, int dj) const {
        const auto i = std::int64_t(std::floor(x.x / cell_)) + di;
        const auto j = std::int64_t(std::floor(x.y / cell_)) + dj;
        return (std::uint64_t(i) << 32) ^ (std::uint64_t(j) & 0xffffffffULL);
    }
    double cell_;
    std::unordered_map<std::uint64_t, std::vector<int>> cells_;
};

/// Clip the segments to the patch, weld end points (onto the boundary, onto
/// each other) and split every segment at the end points of others lying on
/// it, so that T-junctions share one double value exactly. A grid over the
/// welded points keeps both steps near linear in the number of segments.
std::vector<std::pair<Vec2, Vec2>> nodeSegments(const std::vector<Vec2>& poly,
                                                const std::vector<DiscontinuitySegment>& segs,
                                                double tol,
                                                std::vector<std::vector<double>>& onEdge,
                                                DisplayMeshStats& stats) {
    const std::size_t k = poly.size();
    onEdge.assign(k, {});
    Vec2 lo(kInf), hi(-kInf);
    for (const Vec2& q : poly) {
        lo = glm::min(lo, q);
        hi = glm::max(hi, q);
    }
    const double extent = std::max(hi.x - lo.x, hi.y - lo.y);
    const double cell =
        std::max(2.0 * tol, extent / std::max(1.0, std::sqrt(double(2 * segs.size()))));
    PointGrid grid(std::max(cell, 1e-300));
    std::vector<Vec2> welded;
    // End points with a feature key (discontinuity.h) weld by key first:
    // the same line's hit, even where rounding put the copies further apart
    // than tol (up to a sanity bound of 1000 tol).
    std::unordered_map<std::int64_t, int> byKey;
    auto weld = [&](Vec2 x, std::int64_t key) {
        if (key >= 0) {
            const auto it = byKey.find(key);
            if (it != byKey.end() && glm::length(welded[it->second] - x) <= 1e3 * tol) {
                ++stats.featureWelds;
                return welded[it->second];
            }
        }
        // The first welded point within tol, as a scan in welding order.
        int first = -1;
        grid.forNear(x, [&](int id) {
            if (glm::length(welded[id] - x) <= tol && (first < 0 || id < first)) first = id;
        });
        if (first >= 0) {
            if (key >= 0) byKey.emplace(key, first);
            return welded[first];
        }
        for (std::size_t e = 0; e < k; ++e) {
            double t;
            if (segmentDistance(x, poly[e], poly[(e + 1) % k], t) <= tol) {
                t = std::clamp(t, 0.0, 1.0);
                x = poly[e] + t * (poly[(e + 1) % k] - poly[e]);
                if (t <= 0.0) x = poly[e];
                if (t >= 1.0) x = poly[(e + 1) % k];
                onEdge[e].push_back(t);
                break;
            }
        }
        if (key >= 0) byKey.emplace(key, int(welded.size()));
        grid.insert(int(welded.size()), x);
        welded.push_back(x);
        return x;
    };
    std::vector<std::pair<Vec2, Vec2>> in;
    for (const auto& s : segs) {
        Vec2 a = s.a, b = s.b;
        if (!dm::clipToConvex2d(poly, a, b, tol) || glm::length(b - a) <= tol) {
            ++stats.segmentsSkipped;
            continue;
        }
        // Clipping to the patch moves an end off its feature.
        const bool aKept = glm::length(a - s.a) <= tol, bKept = glm::length(b - s.b) <= tol;
        a = weld(a, aKept ? s.keyA : -1);
        b = weld(b, bKept ? s.keyB : -1);
        if (glm::length(b - a) <= tol) {
            ++stats.segmentsSkipped;
            continue;
        }
        in.emplace_back(a, b);
    }
    std::vector<std::pair<Vec2, Vec2>> out;
    std::vector<int> seen(welded.size(), -1);
    for (std::size_t i = 0; i < in.size(); ++i) {
        const Vec2 a = in[i].first, b = in[i].second;  // not a binding: clang 14 cannot capture one
        const double len = glm::length(b - a);
        std::vector<std::pair<double, Vec2>> cuts{{0.0, a}, {1.0, b}};
        // Samples along the segment no further apart than a cell: a point
        // within tol <= cell / 2 of the segment is within a cell of one.
        const int steps = 1 + int(std::ceil(len / grid.cell()));
        for (int j = 0; j <= steps; ++j)
            grid.forNear(a + (double(j) / steps) * (b - a), [&](int id) {
                if (seen[id] == int(i)) return;
                seen[id] = int(i);
                double t;
                const Vec2 x = welded[id];
                if (segmentDistance(x, a, b, t) <= tol && t * len > tol && (1 - t) * len > tol)
                    cuts.emplace_back(t, x);
            });
        std::sort(cuts.begin(), cuts.end(), [](const auto& u, const auto& v) {
            return u.first < v.first ||
                   (u.first == v.first && (u.second.x < v.second.x ||
                                           (u.second.x == v.second.x && u.second.y < v.second.y)));
        });
        for (std::size_t c = 0; c + 1 < cuts.size(); ++c)
            if (glm::length(cuts[c + 1].second - cuts[c].second) > tol)
                out.emplace_back(cuts[c].second, cuts[c + 1].second);
        ++stats.segmentsInserted;
    }
    return out;
}

/// The width of convex polygon `poly`: the least over its edges of its
/// extent across the edge's line (a convex polygon's narrowest direction
/// is across one of its edges).
double convexWidth(const std::vector<Vec2>& poly) {
    const std::size_t k = poly.size();
    double width = kInf;
    for (std::size_t i = 0; i < k; ++i) {
        const Vec2 a = poly[i], d = poly[(i + 1) % k] - a;
        const double len = glm::length(d);
        if (!(len > 0.0)) continue;
        double across = 0.0;
        for (const Vec2& q : poly) across = std::max(across, std::abs(cross2(d, q - a)) / len);
        width = std::min(width, across);
    }
    return width;
}

class PatchMesher {
  public:
    PatchMesher(const Patch& patch, double tol) : patch_(patch), tol_(tol) {}

    /// Phase 1: boundary and segments, optionally refined.
    void build(const std::vector<DiscontinuitySegment>& segs, const std::vector<Vec2>& extra,
               const DisplayMeshOptions& opt, double sceneDiameter, DisplayMeshStats& stats) {
        const auto& poly = patch_.local;
        const std::size_t k = poly.size();
        std::vector<std::vector<double>> onEdge;
        const auto noded = nodeSegments(poly, segs, tol_, onEdge, stats);
        // The boundary as one closed polyline through the snapped points.
        std::vector<EK::Point_2> boundary;
        for (std::size_t e = 0; e < k; ++e) {
            boundary.emplace_back(poly[e].x, poly[e].y);
            auto& ts = onEdge[e];
            std::sort(ts.begin(), ts.end());
            const double len = glm::length(poly[(e + 1) % k] - poly[e]);
            double last = 0.0;
            for (double t : ts) {
                if ((t - last) * len <= tol_ || (1.0 - t) * len <= tol_) continue;
                const Vec2 x = poly[e] + t * (poly[(e + 1) % k] - poly[e]);
                boundary.emplace_back(x.x, x.y);
                last = t;
            }
        }
        // Phase A: exact crossings.
        ECDT exact;
        exact.insert_constraint(boundary.begin(), boundary.end(), true);
        for (const auto& [a, b] : noded)
            exact.insert_constraint(EK::Point_2(a.x, a.y), EK::Point_2(b.x, b.y));
        // Phase B: the same vertices (welded within tol) and constrained edges in doubles.
        std::map<ECDT::Vertex_handle, CDT::Vertex_handle> map;
        // Welding within tol through a grid of cells of side tol: a match
        // lies in the 3 x 3 cells around the point's own.
        std::vector<std::pair<Vec2, CDT::Vertex_handle>> placed;
        std::unordered_map<std::uint64_t, std::vector<int>> grid;
        const double cell = std::max(tol_, 1e-300);
        auto cellKey = [](std::int64_t i, std::int64_t j) {
            return (std::uint64_t(i) << 32) ^ (std::uint64_t(j) & 0xffffffffULL);
        };
        for (auto v = exact.finite_vertices_begin(); v != exact.finite_vertices_end(); ++v) {
            const Vec2 x = toVec(v->point());
            const auto ci = std::int64_t(std::floor(x.x / cell));
            const auto cj = std::int64_t(std::floor(x.y / cell));
            CDT::Vertex_handle h;
            int best = -1;
            for (std::int64_t di = -1; di <= 1; ++di)
                for (std::int64_t dj = -1; dj <= 1; ++dj) {
                    const auto it = grid.find(cellKey(ci + di, cj + dj));
                    if (it == grid.end()) continue;
                    // The last placed match, as the linear scan before took.
                    for (const int k : it->second)
                        if (glm::length(x - placed[k].first) <= tol_) best = std::max(best, k);
                }
            if (best >= 0) h = placed[best].second;
            if (h == CDT::Vertex_handle()) {
                h = cdt_.insert(Point(x.x, x.y));
                grid[cellKey(ci, cj)].push_back(int(placed.size()));
                placed.emplace_back(x, h);
            }
            map[v] = h;
        }
        const std::size_t placedVertices = cdt_.number_of_vertices();
        for (auto e = exact.finite_edges_begin(); e != exact.finite_edges_end(); ++e) {
            if (!exact.is_constrained(*e)) continue;
            const auto va = map[e->first->vertex(exact.cw(e->second))];
            const auto vb = map[e->first->vertex(exact.ccw(e->second))];
            if (va != vb) cdt_.insert_constraint(va, vb);
        }
        // Rounding and welding can make nearly touching constraints cross in
        // doubles; the triangulation then adds approximate crossing points,
        // on which CGAL's Delaunay refinement is not safe (it crashed on the
        // floor of experiments/scenes/furnished_room.obj). Such a patch keeps
        // its constrained triangulation unrefined.
        const bool crossed = cdt_.number_of_vertices() != placedVertices;
        if (crossed)
            ++stats.patchesUnrefined;
        else if (opt.refineSize > 0) {
            const double size = opt.refineSize * sceneDiameter;
            // A patch narrower than the floor (a strip along a frame, the
            // side of a thin board) is refined for size only: its triangles
            // cannot be both well shaped and above the floor, and shape
            // refinement and the split of encroached edges would fill it
            // with points spaced by the floor along its length, dozens per
            // patch for a field that its width does not resolve anyway.
            const bool sizeOnly = convexWidth(poly) < opt.shapeFloor * size;
            const double floor = sizeOnly ? 1.0 : opt.shapeFloor;
            cdt_.minSquaredEdge = (floor * size) * (floor * size);
            refineDelaunayMesh(cdt_, Criteria(opt.shapeBound, size,
                                              sizeOnly ? kInf : opt.shapeFloor));
        }
        // Extra points strictly inside the patch as vertices (those on its
        // boundary come in through the conforming pass where they matter),
        // after any refinement: CGAL's refinement is not safe on the dense
        // clusters of points near constraints that leaf corners make.
        for (const Vec2& x : extra) {
            Vec2 a = x, b = x;
            if (!dm::clipToConvex2d(poly, a, b, tol_)) continue;
            bool inside = true;
            for (std::size_t e = 0; e < k && inside; ++e) {
                double t = 0.0;
                inside = segmentDistance(x, poly[e], poly[(e + 1) % k], t) > 4.0 * tol_;
            }
            if (inside) cdt_.insert(Point(x.x, x.y));
        }
    }

    /// Vertices of the current triangulation in world space.
    std::vector<Vec3> worldVertices() const {
        std::vector<Vec3> out;
        for (auto v = cdt_.finite_vertices_begin(); v != cdt_.finite_vertices_end(); ++v)
            out.push_back(patch_.frame.toWorld(toVec(v->point())));
        return out;
    }

    /// Phase 2: insert a vertex of a neighbouring patch that lies on this
    /// patch. On a constrained edge (boundary, contact line) the edge is split
    /// there, rather than shadowed by a vertex next to it. Returns true if a
    /// vertex was added.
    bool insertConforming(Vec3 x3) {
        if (std::abs(patch_.frame.height(x3)) > tol_) return false;
        const Vec2 x = patch_.frame.toLocal(x3);
        Vec2 a = x, b = x;
        if (!dm::clipToConvex2d(patch_.local, a, b, tol_)) return false;
        const Point px(x.x, x.y);
        CDT::Face_handle f = cdt_.locate(px);
        // Faces near the point: the located face, its neighbours, and the
        // faces around their vertices.
        std::vector<CDT::Face_handle> near{f};
        for (int i = 0; i < 3; ++i) near.push_back(f->neighbor(i));
        for (int i = 0; i < 3; ++i) {
            if (cdt_.is_infinite(f->vertex(i))) continue;
            auto c = cdt_.incident_faces(f->vertex(i)), done = c;
            do near.push_back(c);
            while (++c != done);
        }
        double bestEdge = kInf;
        CDT::Vertex_handle ea, eb;
        for (const auto& g : near) {
            for (int i = 0; i < 3; ++i) {
                const auto v = g->vertex(i);
                if (!cdt_.is_infinite(v) && glm::length(toVec(v->point()) - x) <= tol_)
                    return false;  // already there
            }
            if (cdt_.is_infinite(g)) continue;
            for (int i = 0; i < 3; ++i) {
                if (!cdt_.is_constrained({g, i})) continue;
                const auto va = g->vertex(cdt_.cw(i)), vb = g->vertex(cdt_.ccw(i));
                double t;
                const double d = segmentDistance(x, toVec(va->point()), toVec(vb->point()), t);
                if (d < bestEdge && t > 0 && t < 1) bestEdge = d, ea = va, eb = vb;
            }
        }
        if (bestEdge > tol_) {
            // Not found near the located face (a point just outside the hull
            // may be located in a distant infinite face): scan all constraints.
            for (auto e = cdt_.finite_edges_begin(); e != cdt_.finite_edges_end(); ++e) {
                if (!cdt_.is_constrained(*e)) continue;
                const auto va = e->first->vertex(cdt_.cw(e->second));
                const auto vb = e->first->vertex(cdt_.ccw(e->second));
                const Vec2 pa = toVec(va->point()), pb = toVec(vb->point());
                if (glm::length(pa - x) <= tol_ || glm::length(pb - x) <= tol_) return false;
                double t;
                const double d = segmentDistance(x, pa, pb, t);
                if (d < bestEdge && t > 0 && t < 1) bestEdge = d, ea = va, eb = vb;
            }
        }
        if (bestEdge <= tol_) {
            // Split the edge at the foot of the point, not at the point:
            // inserting it up to tol_ off the edge would notch the boundary
            // (or a contact line) inwards or outwards and change the area.
            const Vec2 pa = toVec(ea->point()), pb = toVec(eb->point());
            double t;
            segmentDistance(x, pa, pb, t);
            const Vec2 foot = pa + t * (pb - pa);
            CDT::Face_handle g;
            int i;
            if (cdt_.is_edge(ea, eb, g, i)) cdt_.remove_constrained_edge(g, i);
            const auto vx = cdt_.insert(Point(foot.x, foot.y));
            cdt_.insert_constraint(ea, vx);
            cdt_.insert_constraint(vx, eb);
        } else {
            cdt_.insert(px);
        }
        return true;
    }
    /// Triangles inside the patch: faces not reachable from the infinite face
    /// without crossing a constraint.
    void extract(int patchId, DisplayMesh& mesh) {
        std::map<CDT::Face_handle, bool> outside;
        std::queue<CDT::Face_handle> queue;
        for (auto c = cdt_.incident_faces(cdt_.infinite_vertex()), d = c;;) {
            if (!outside[c]) outside[c] = true, queue.push(c);
            if (++c == d) break;
        }
        while (!queue.empty()) {
            const auto f = queue.front();
            queue.pop();
            for (int i = 0; i < 3; ++i) {
                if (cdt_.is_constrained({f, i})) continue;
                const auto g = f->neighbor(i);
                if (!outside[g]) outside[g] = true, queue.push(g);
            }
        }
        // CGAL's containers and the mesher's queues follow memory addresses
        // (ties broken by handle), which differ from run to run with the heap;
        // a canonical order, vertices by their coordinates and triangles by
        // their vertices, makes the output the same for any thread count.
        std::map<CDT::Vertex_handle, int> index;
        std::vector<Vec2> pts;
        std::vector<std::array<int, 3>> tris;
        auto vid = [&](CDT::Vertex_handle v) {
            auto [it, inserted] = index.try_emplace(v, int(pts.size()));
            if (inserted) pts.push_back(toVec(v->point()));
            return it->second;
        };
        for (auto f = cdt_.finite_faces_begin(); f != cdt_.finite_faces_end(); ++f) {
            if (outside[f]) continue;
            tris.push_back({vid(f->vertex(0)), vid(f->vertex(1)), vid(f->vertex(2))});
        }
        std::vector<int> order(pts.size());
        for (std::size_t i = 0; i < order.size(); ++i) order[i] = int(i);
        std::sort(order.begin(), order.end(), [&](int a, int b) {
            return pts[a].x < pts[b].x || (pts[a].x == pts[b].x && pts[a].y < pts[b].y);
        });
        std::vector<int> rank(pts.size());
        const int base = int(mesh.vertices.size());
        for (std::size_t r = 0; r < order.size(); ++r) {
            rank[order[r]] = base + int(r);
            const Vec2 q = pts[order[r]];
            mesh.vertices.push_back(patch_.frame.toWorld(q));
            mesh.local.push_back(q);
            mesh.vertexPatch.push_back(patchId);
        }
        for (auto& t : tris) {
            for (int& c : t) c = rank[c];
            // Smallest id first, orientation kept.
            while (t[0] > t[1] || t[0] > t[2]) t = {t[1], t[2], t[0]};
        }
        std::sort(tris.begin(), tris.end());
        for (const auto& t : tris) {
            mesh.triangles.push_back(t);
            mesh.trianglePatch.push_back(patchId);
        }
    }

    void reset() { cdt_.clear(); }

  private:
    const Patch& patch_;
    double tol_;
    CDT cdt_;
};

}  // namespace

double estimateRefinedTriangles(const Scene& scene, const DisplayMeshOptions& options) {
    if (!(options.refineSize > 0)) return 0.0;
    const double edge = options.refineSize * scene.diameter();
    double area = 0.0;
    for (const Patch& p : scene.patches) area += p.area;
    return area / (std::sqrt(3.0) / 4.0 * edge * edge);
}

void checkDisplayMeshBudget(const Scene& scene, const DisplayMeshOptions& options) {
    const double n = estimateRefinedTriangles(scene, options);
    if (n > options.maxRefinedTriangles)
        throw Error(
            fmt::format("display mesh: a refinement size of {:g} of the scene diameter "
                        "gives at least {:.3g} triangles, above the limit of {:.3g}: use "
                        "a size of {:.3g} or more",
                        options.refineSize, n, options.maxRefinedTriangles,
                        options.refineSize * std::sqrt(n / options.maxRefinedTriangles)));
}

DisplayMesh buildDisplayMesh(const Scene& scene, const DiscontinuitySet& set,
                             const DisplayMeshOptions& options) {
    checkDisplayMeshBudget(scene, options);
    const auto start = std::chrono::steady_clock::now();
    DisplayMesh mesh;
    const int n = int(scene.patches.size());
    if (n == 0) return mesh;
    const double diameter = scene.diameter();
    const double tol = options.relTolerance * diameter;
    static const std::vector<DiscontinuitySegment> kNone;
    static const std::vector<Vec2> kNoPoints;
    auto extraOf = [&](int p) -> const std::vector<Vec2>& {
        return p < int(options.extraPoints.size()) ? options.extraPoints[p] : kNoPoints;
    };
    // Patch by patch, each with its own triangulation and counters, in
    // parallel: a patch's mesh reads only its own segments and points (and,
    // in the conforming pass, the other patches' vertices from before that
    // pass), and the extraction below puts it in a canonical order, so the
    // mesh is the same for any thread count. In a room of 10^5 polygons the
    // serial loop took a core for 15 s while the other waited.
    std::vector<std::unique_ptr<PatchMesher>> meshers(static_cast<std::size_t>(n));
    std::vector<DisplayMeshStats> perPatch(static_cast<std::size_t>(n));
    std::vector<std::string> failures(static_cast<std::size_t>(n));
    ProgressReporter triangulation(options.progress, "display mesh (triangulation)",
                                   std::uint64_t(n), "patches");
    tbb::parallel_for(tbb::blocked_range<int>(0, n, 1), [&](const tbb::blocked_range<int>& r) {
        for (int p = r.begin(); p != r.end(); ++p) {
            meshers[p] = std::make_unique<PatchMesher>(scene.patches[p], tol);
            const auto& segs = p < int(set.perPatch.size()) ? set.perPatch[p] : kNone;
            DisplayMeshStats& st = perPatch[p];
            try {
                meshers[p]->build(segs, extraOf(p), options, diameter, st);
            } catch (const std::exception& e) {
                failures[p] = e.what();
                st = DisplayMeshStats{};
                ++st.patchesFailed;
                st.segmentsSkipped += std::int64_t(segs.size());
                meshers[p] = std::make_unique<PatchMesher>(scene.patches[p], tol);
                meshers[p]->build(kNone, extraOf(p), DisplayMeshOptions{}, diameter, st);
            }
            triangulation.advance(1);
        }
    });
    triangulation.finish();
    for (int p = 0; p < n; ++p) {
        if (!failures[p].empty())
            log().warn("discontinuity mesh of patch {} failed ({}); using its boundary only", p,
                       failures[p]);
        mesh.stats.segmentsInserted += perPatch[p].segmentsInserted;
        mesh.stats.featureWelds += perPatch[p].featureWelds;
        mesh.stats.segmentsSkipped += perPatch[p].segmentsSkipped;
        mesh.stats.patchesFailed += perPatch[p].patchesFailed;
        mesh.stats.patchesUnrefined += perPatch[p].patchesUnrefined;
    }
    if (options.conforming) {
        // Every patch's vertices sorted by x, so that a neighbour scans only
        // those inside its own box's x range.
        std::vector<std::vector<Vec3>> verts(static_cast<std::size_t>(n));
        tbb::parallel_for(tbb::blocked_range<int>(0, n, 64), [&](const tbb::blocked_range<int>& r) {
            for (int p = r.begin(); p != r.end(); ++p) {
                verts[p] = meshers[p]->worldVertices();
                std::sort(verts[p].begin(), verts[p].end(),
                          [](const Vec3& a, const Vec3& b) { return a.x < b.x; });
            }
        });
        const PatchBvh bvh(scene);
        std::vector<std::int64_t> added(static_cast<std::size_t>(n), 0);
        ProgressReporter conforming(options.progress, "display mesh (conforming)", std::uint64_t(n),
                                    "patches");
        tbb::parallel_for(tbb::blocked_range<int>(0, n, 1), [&](const tbb::blocked_range<int>& r) {
            for (int p = r.begin(); p != r.end(); ++p) {
                conforming.advance(1);
                Bounds3 box = bvh.patchBounds(p);
                box.lo -= Vec3(tol);
                box.hi += Vec3(tol);
                const Patch& pp = scene.patches[p];
                bvh.query(
                    [&](const Bounds3& b) {
                        return b.overlaps(box) &&
                               dm::boxTouchesPlane(b, pp.frame.origin, pp.frame.n, tol);
                    },
                    [&](int q) {
                        if (q == p) return;
                        const auto& vq = verts[q];
                        auto it = std::lower_bound(vq.begin(), vq.end(), box.lo.x,
                                                   [](const Vec3& v, double x) { return v.x < x; });
                        for (; it != vq.end() && it->x <= box.hi.x; ++it) {
                            const Vec3& x = *it;
                            if (x.y < box.lo.y || x.y > box.hi.y || x.z < box.lo.z ||
                                x.z > box.hi.z)
                                continue;
                            if (meshers[p]->insertConforming(x)) ++added[p];
                        }
                    });
            }
        });
        for (const std::int64_t a : added) mesh.stats.conformingPoints += a;
    }
    ProgressReporter extraction(options.progress, "display mesh (extraction)", std::uint64_t(n),
                                "patches");
    for (int p = 0; p < n; ++p) {
        extraction.advance(1);
        meshers[p]->extract(p, mesh);
        meshers[p].reset();
        mesh.patchVertexBegin.push_back(int(mesh.vertices.size()));
        mesh.patchTriangleBegin.push_back(int(mesh.triangles.size()));
    }
    extraction.finish();
    mesh.stats.vertices = std::int64_t(mesh.vertices.size());
    mesh.stats.triangles = std::int64_t(mesh.triangles.size());
    mesh.stats.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return mesh;
}

}  // namespace hrad::dm
