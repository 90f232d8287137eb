// MeshSolution helpers, point queries on a solution (SolutionField) and the
// mesh.vtp content.
#include <hrad/core/error.h>
#include <hrad/core/polygon.h>
#include <hrad/core/segment_distance.h>
#include <hrad/core/solution.h>
#include <hrad/core/vertex_weld.h>

#include <algorithm>
#include <array>
#include <cmath>

namespace hrad {

// ---------------------------------------------------------------------------
// MeshSolution

std::vector<Vec3> MeshSolution::polygon(std::size_t e) const {
    std::vector<Vec3> poly;
    poly.reserve(cornerOffset[e + 1] - cornerOffset[e]);
    for (std::uint32_t k = cornerOffset[e]; k < cornerOffset[e + 1]; ++k)
        poly.push_back(vertices[corners[k]]);
    return poly;
}

void MeshSolution::addElement(std::span<const std::uint32_t> cornerIds, int patchId, int lvl,
                              Color b) {
    HRAD_ASSERT(cornerIds.size() >= 3, "element with {} corners", cornerIds.size());
    if (cornerOffset.empty()) cornerOffset.push_back(0);
    for (std::uint32_t id : cornerIds) {
        HRAD_ASSERT(id < vertices.size(), "corner {} of {} vertices", id, vertices.size());
        corners.push_back(id);
    }
    cornerOffset.push_back(std::uint32_t(corners.size()));
    patch.push_back(patchId);
    level.push_back(lvl);
    area.push_back(polygonArea(polygon(patch.size() - 1)));
    radiosity.push_back(b);
}

namespace {

std::vector<Color> areaWeightedVertexValues(const MeshSolution& sol) {
    std::vector<Color> sum(sol.vertices.size(), Color(0.0));
    std::vector<double> w(sol.vertices.size(), 0.0);
    for (std::size_t e = 0; e < sol.size(); ++e) {
        const double a = e < sol.area.size() ? sol.area[e] : polygonArea(sol.polygon(e));
        for (std::uint32_t k = sol.cornerOffset[e]; k < sol.cornerOffset[e + 1]; ++k) {
            sum[sol.corners[k]] += a * sol.radiosity[e];
            w[sol.corners[k]] += a;
        }
    }
    for (std::size_t v = 0; v < sum.size(); ++v)
        if (w[v] > 0.0) sum[v] /= w[v];
    return sum;
}

}  // namespace

void MeshSolution::weldVertices(double tol, std::span<const int> vertexGroup) {
    HRAD_ASSERT(vertexGroup.empty() || vertexGroup.size() == vertices.size());
    const std::size_t n = vertices.size();
    Vec3 origin(kInf);
    for (const Vec3& p : vertices) origin = glm::min(origin, p);
    VertexWelder welder(tol, n ? origin : Vec3(0.0));
    std::vector<std::uint32_t> remap(n);
    for (std::size_t i = 0; i < n; ++i)
        remap[i] = welder.weld(vertices[i], vertexGroup.empty() ? 0 : vertexGroup[i]);

    // Remap corners; drop corners that collapsed onto their predecessor,
    // unless that would leave fewer than three.
    std::vector<std::uint32_t> newCorners, newOffset{0};
    newCorners.reserve(corners.size());
    std::vector<std::uint32_t> poly;
    for (std::size_t e = 0; e + 1 < cornerOffset.size(); ++e) {
        poly.clear();
        for (std::uint32_t k = cornerOffset[e]; k < cornerOffset[e + 1]; ++k) {
            const std::uint32_t v = remap[corners[k]];
            if (poly.empty() || poly.back() != v) poly.push_back(v);
        }
        while (poly.size() > 1 && poly.back() == poly.front()) poly.pop_back();
        if (poly.size() < 3) {
            poly.clear();
            for (std::uint32_t k = cornerOffset[e]; k < cornerOffset[e + 1]; ++k)
                poly.push_back(remap[corners[k]]);
        }
        newCorners.insert(newCorners.end(), poly.begin(), poly.end());
        newOffset.push_back(std::uint32_t(newCorners.size()));
    }
    const bool hadVertexValues = vertexRadiosity.size() == n;
    vertices = welder.takePoints();
    corners = std::move(newCorners);
    cornerOffset = std::move(newOffset);
    if (hadVertexValues) reconstructVertexRadiosity();
}

void MeshSolution::reconstructVertexRadiosity() {
    vertexRadiosity = areaWeightedVertexValues(*this);
}

// ---------------------------------------------------------------------------
// SolutionField

namespace {

// Closest point to q on the boundary of a polygon.
Vec2 closestOnBoundary(std::span<const Vec2> poly, Vec2 q) {
    double best = kInf;
    Vec2 bestP = poly[0];
    for (std::size_t i = 0; i < poly.size(); ++i) {
        const Vec2 p = closestPointOnSegment(q, poly[i], poly[(i + 1) % poly.size()]);
        const double d = glm::dot(q - p, q - p);
        if (d < best) {
            best = d;
            bestP = p;
        }
    }
    return bestP;
}

// Point in a convex polygon of either orientation, with a tolerance `eps`
// in length units (points within eps outside an edge count as inside).
bool insideConvex(std::span<const Vec2> poly, Vec2 q, double eps) {
    const double s = signedArea2d(poly) >= 0.0 ? 1.0 : -1.0;
    for (std::size_t i = 0; i < poly.size(); ++i) {
        const Vec2 a = poly[i], b = poly[(i + 1) % poly.size()];
        const double len = glm::length(b - a);
        if (s * cross2(b - a, q - a) < -eps * len) return false;
    }
    return true;
}

double distance2ToConvex(std::span<const Vec2> poly, Vec2 q) {
    if (insideConvex(poly, q, 0.0)) return 0.0;
    double best = kInf;
    for (std::size_t i = 0; i < poly.size(); ++i)
        best = std::min(best, segmentDistance2(q, poly[i], poly[(i + 1) % poly.size()]));
    return best;
}

}  // namespace

/// Mean value coordinates (Floater 2003), in the form of Hormann and
/// Floater 2006, eq. 11: w_i = (tan(a_{i-1}/2) + tan(a_i/2)) / r_i with
/// tan(a_i/2) = (r_i r_{i+1} - D_i) / A_i. Exact at vertices and on edges
/// (linear there), linear precision inside.
Color meanValueInterpolate(std::span<const Vec2> poly, std::span<const Color> values, Vec2 q) {
    const std::size_t n = poly.size();
    std::vector<Vec2> s(n);
    std::vector<double> r(n), t(n);
    double scale = 0.0;
    for (std::size_t i = 0; i < n; ++i) scale = std::max(scale, glm::length(poly[i] - poly[0]));
    const double tiny = 1e-12 * std::max(scale, 1e-300);
    for (std::size_t i = 0; i < n; ++i) {
        s[i] = poly[i] - q;
        r[i] = glm::length(s[i]);
        if (r[i] <= tiny) return values[i];
    }
    for (std::size_t i = 0; i < n; ++i) {
        const std::size_t j = (i + 1) % n;
        const double A = cross2(s[i], s[j]), D = glm::dot(s[i], s[j]);
        if (std::abs(A) <= 1e-12 * r[i] * r[j] && D < 0.0)  // q on edge (i, j)
            return (r[j] * values[i] + r[i] * values[j]) / (r[i] + r[j]);
        // A = 0 with D > 0: q on the edge's line beyond it, where the angle
        // and its half-tangent are 0 (the quotient is 0 / 0).
        t[i] = A != 0.0 ? (r[i] * r[j] - D) / A : 0.0;
    }
    Color sum(0.0);
    double wsum = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        const double w = (t[(i + n - 1) % n] + t[i]) / r[i];
        sum += w * values[i];
        wsum += w;
    }
    return wsum != 0.0 ? sum / wsum : values[0];
}

struct SolutionField::Impl {
    const Scene* scene = nullptr;
    const MeshSolution* sol = nullptr;
    std::vector<Vec2> local;  ///< element corners in their patch's frame (cornerOffset)
    std::vector<Color> vertexValues;

    /// Per patch: a uniform grid over the bounding box of its elements in the
    /// patch frame, each cell listing the elements whose box overlaps it.
    struct Grid {
        Vec2 lo{0.0}, hi{0.0};
        int nu = 0, nv = 0;
        double eps = 0.0;  ///< inside tolerance, relative to the patch size
        std::vector<std::uint32_t> cellStart;
        std::vector<int> items;
        std::vector<int> elements;
    };
    std::vector<Grid> grids;

    std::span<const Vec2> poly(int e) const {
        const auto o = sol->cornerOffset[e];
        return {local.data() + o, local.data() + sol->cornerOffset[e + 1]};
    }
    int cellIndex(const Grid& g, int iu, int iv) const { return iv * g.nu + iu; }
    void cellOf(const Grid& g, Vec2 q, int& iu, int& iv) const {
        const Vec2 ext = g.hi - g.lo;
        const double fu = ext.x > 0 ? (q.x - g.lo.x) / ext.x : 0.0;
        const double fv = ext.y > 0 ? (q.y - g.lo.y) / ext.y : 0.0;
        iu = std::clamp(int(std::floor(fu * g.nu)), 0, g.nu - 1);
        iv = std::clamp(int(std::floor(fv * g.nv)), 0, g.nv - 1);
    }

    void build() {
        const std::size_t np = scene->patches.size();
        grids.assign(np, {});
        local.resize(sol->corners.size());
        // Elements of no area (a display mesh's collinear slivers) contain
        // every point of their line by insideConvex, and interpolate nothing;
        // they are located only on a patch that has no other element.
        std::vector<std::vector<int>> degenerate(np);
        for (std::size_t e = 0; e < sol->size(); ++e) {
            const int p = sol->patch[e];
            HRAD_ASSERT(p >= 0 && std::size_t(p) < np, "element {} on patch {} of {}", e, p, np);
            const Frame& f = scene->patches[p].frame;
            for (std::uint32_t k = sol->cornerOffset[e]; k < sol->cornerOffset[e + 1]; ++k)
                local[k] = f.toLocal(sol->vertices[sol->corners[k]]);
            const auto P = poly(int(e));
            double reach = 0.0;
            for (Vec2 v : P) reach = std::max(reach, glm::length(v - P[0]));
            const bool noArea = std::abs(signedArea2d(P)) <= 1e-12 * reach * reach;
            (noArea ? degenerate[p] : grids[p].elements).push_back(int(e));
        }
        for (std::size_t p = 0; p < np; ++p)
            if (grids[p].elements.empty()) grids[p].elements = std::move(degenerate[p]);
        for (std::size_t p = 0; p < np; ++p) buildGrid(grids[p]);
    }

    void buildGrid(Grid& g) {
        if (g.elements.empty()) return;
        g.lo = Vec2(kInf);
        g.hi = Vec2(-kInf);
        for (int e : g.elements)
            for (Vec2 q : poly(e)) {
                g.lo = glm::min(g.lo, q);
                g.hi = glm::max(g.hi, q);
            }
        const Vec2 ext = g.hi - g.lo;
        g.eps = 1e-9 * std::max(ext.x, ext.y);
        const double n = double(g.elements.size());
        const double aspect = ext.y > 0 ? std::clamp(ext.x / ext.y, 1e-3, 1e3) : 1e3;
        g.nu = std::clamp(int(std::ceil(std::sqrt(n * aspect))), 1, 1024);
        g.nv = std::clamp(int(std::ceil(n / g.nu)), 1, 1024);
        std::vector<std::array<int, 4>> ranges;
        ranges.reserve(g.elements.size());
        std::vector<std::uint32_t> count(std::size_t(g.nu) * g.nv + 1, 0);
        for (int e : g.elements) {
            Vec2 lo(kInf), hi(-kInf);
            for (Vec2 q : poly(e)) {
                lo = glm::min(lo, q);
                hi = glm::max(hi, q);
            }
            int u0, v0, u1, v1;
            cellOf(g, lo - Vec2(g.eps), u0, v0);
            cellOf(g, hi + Vec2(g.eps), u1, v1);
            ranges.push_back({u0, v0, u1, v1});
            for (int v = v0; v <= v1; ++v)
                for (int u = u0; u <= u1; ++u) ++count[cellIndex(g, u, v) + 1];
        }
        for (std::size_t c = 1; c < count.size(); ++c) count[c] += count[c - 1];
        g.cellStart = count;
        g.items.resize(count.back());
        for (std::size_t i = 0; i < g.elements.size(); ++i) {
            const auto& rg = ranges[i];
            for (int v = rg[1]; v <= rg[3]; ++v)
                for (int u = rg[0]; u <= rg[2]; ++u)
                    g.items[count[cellIndex(g, u, v)]++] = g.elements[i];
        }
    }

    int locate(int patch, Vec2 q) const {
        if (patch < 0 || std::size_t(patch) >= grids.size()) return -1;
        const Grid& g = grids[patch];
        if (g.elements.empty()) return -1;
        int iu, iv;
        cellOf(g, q, iu, iv);
        const int c = cellIndex(g, iu, iv);
        for (std::uint32_t k = g.cellStart[c]; k < g.cellStart[c + 1]; ++k)
            if (insideConvex(poly(g.items[k]), q, g.eps)) return g.items[k];
        // Outside every element (a point off the patch by rounding, or a
        // mesh that does not cover it): the nearest element, first among
        // the neighbouring cells, then among all.
        int best = -1;
        double bestD = kInf;
        for (int v = std::max(iv - 1, 0); v <= std::min(iv + 1, g.nv - 1); ++v)
            for (int u = std::max(iu - 1, 0); u <= std::min(iu + 1, g.nu - 1); ++u) {
                const int cc = cellIndex(g, u, v);
                for (std::uint32_t k = g.cellStart[cc]; k < g.cellStart[cc + 1]; ++k) {
                    const double d = distance2ToConvex(poly(g.items[k]), q);
                    if (d < bestD) {
                        bestD = d;
                        best = g.items[k];
                    }
                }
            }
        if (best >= 0) return best;
        for (int e : g.elements) {
            const double d = distance2ToConvex(poly(e), q);
            if (d < bestD) {
                bestD = d;
                best = e;
            }
        }
        return best;
    }
};

SolutionField::SolutionField(const Scene& scene, const MeshSolution& sol)
    : impl_(std::make_unique<Impl>()) {
    HRAD_ASSERT(sol.cornerOffset.size() == sol.size() + 1 && sol.radiosity.size() == sol.size(),
                "inconsistent MeshSolution arrays");
    impl_->scene = &scene;
    impl_->sol = &sol;
    impl_->vertexValues = sol.vertexRadiosity.size() == sol.vertices.size()
                              ? sol.vertexRadiosity
                              : areaWeightedVertexValues(sol);
    impl_->build();
}

SolutionField::~SolutionField() = default;

int SolutionField::locate(int patch, Vec3 p) const {
    if (patch < 0 || std::size_t(patch) >= impl_->scene->patches.size()) return -1;
    return impl_->locate(patch, impl_->scene->patches[patch].frame.toLocal(p));
}

Color SolutionField::flat(int patch, Vec3 p) const {
    const int e = locate(patch, p);
    return e < 0 ? Color(0.0) : impl_->sol->radiosity[e];
}

Color SolutionField::smooth(int patch, Vec3 p) const {
    if (patch < 0 || std::size_t(patch) >= impl_->scene->patches.size()) return Color(0.0);
    Vec2 q = impl_->scene->patches[patch].frame.toLocal(p);
    const int e = impl_->locate(patch, q);
    if (e < 0) return Color(0.0);
    const auto poly = impl_->poly(e);
    if (!insideConvex(poly, q, 0.0)) q = closestOnBoundary(poly, q);
    const MeshSolution& sol = *impl_->sol;
    Color vals[64];
    std::vector<Color> big;
    Color* v = vals;
    const std::size_t n = poly.size();
    if (n > 64) {
        big.resize(n);
        v = big.data();
    }
    for (std::size_t k = 0; k < n; ++k)
        v[k] = impl_->vertexValues[sol.corners[sol.cornerOffset[e] + k]];
    return meanValueInterpolate(poly, std::span<const Color>(v, n), q);
}

// ---------------------------------------------------------------------------
// mesh.vtp

namespace {

// Rec. 709 luminance of radiosity, the scalar ParaView colours by.
std::vector<double> luminances(const std::vector<Color>& c) {
    std::vector<double> l(c.size());
    for (std::size_t i = 0; i < c.size(); ++i) l[i] = luminance(c[i]);
    return l;
}

}  // namespace

PolyData toPolyData(const Scene& scene, const MeshSolution& sol) {
    const std::size_t n = sol.size();
    PolyData pd;
    pd.points = sol.vertices;
    pd.offsets = sol.cornerOffset;
    if (pd.offsets.empty()) pd.offsets.push_back(0);
    pd.connectivity = sol.corners;

    std::vector<Color> emission(n), reflectance(n);
    std::vector<double> patchId(n), level(n, 0.0), area(n), objectId(n), side(n);
    std::vector<std::string> object(n);
    for (std::size_t e = 0; e < n; ++e) {
        const int p = sol.patch[e];
        objectId[e] = scene.patches[p].group;
        if (scene.patches[p].group >= 0) object[e] = scene.groups[scene.patches[p].group];
        const Material& m = scene.material(scene.patches[p]);
        emission[e] = m.exitance();
        reflectance[e] = m.reflectance;
        patchId[e] = p;
        side[e] = scene.patches[p].back ? 1.0 : 0.0;
        if (e < sol.level.size()) level[e] = sol.level[e];
        area[e] = e < sol.area.size() ? sol.area[e] : polygonArea(sol.polygon(e));
    }
    pd.cellData.push_back(DataArray::colors("radiosity", sol.radiosity));
    pd.cellData.push_back(DataArray::scalar("luminance", luminances(sol.radiosity)));
    pd.cellData.push_back(DataArray::colors("emission", emission));
    pd.cellData.push_back(DataArray::colors("reflectance", reflectance));
    pd.cellData.push_back(DataArray::scalar("patch_id", std::move(patchId)));
    // 1 on the back of a two-sided surface (its own patch, splitTwoSidedSurfaces).
    pd.cellData.push_back(DataArray::scalar("side", std::move(side)));
    pd.cellData.push_back(DataArray::scalar("level", std::move(level)));
    pd.cellData.push_back(DataArray::scalar("area", std::move(area)));
    // The object (OBJ o/g, MGF o path "desk/drawer") of each cell; -1 and ""
    // for none.
    pd.cellData.push_back(DataArray::scalar("object_id", std::move(objectId)));
    pd.cellStrings.emplace_back("object", std::move(object));
    for (const DataArray& a : sol.extraCellData) pd.cellData.push_back(a);
    const std::vector<Color> vertexRadiosity = sol.vertexRadiosity.size() == sol.vertices.size()
                                                   ? sol.vertexRadiosity
                                                   : areaWeightedVertexValues(sol);
    pd.pointData.push_back(DataArray::colors("radiosity", vertexRadiosity));
    pd.pointData.push_back(DataArray::scalar("luminance", luminances(vertexRadiosity)));
    return pd;
}

}  // namespace hrad
