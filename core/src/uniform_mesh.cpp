// Uniform meshing of every patch (Cohen and Wallace 1993, ch. 8): bilinear
// grids on quads, regular 4-way splits of (fan) triangles, with vertices
// welded across patches so that vertex reconstruction has no cracks.
#include <hrad/core/error.h>
#include <hrad/core/log.h>
#include <hrad/core/uniform_mesh.h>
#include <hrad/core/vertex_weld.h>

#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>

#include <cmath>
#include <limits>

namespace hrad {

namespace {

constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();

Vec3 bilinear(std::span<const Vec3> q, double s, double t) {
    return (1 - s) * (1 - t) * q[0] + s * (1 - t) * q[1] + s * t * q[2] + (1 - s) * t * q[3];
}

/// Count of pieces along an edge of length `len` so that none exceeds `maxEdge`.
double piecesFor(double len, double maxEdge) {
    return std::max(1.0, std::ceil(len / maxEdge * (1.0 - 1e-12)));
}

/// Grid size (quads) or split levels (fan triangles) of one patch, in double
/// so that an absurd budget is measured rather than overflowed.
struct LayoutEstimate {
    double gridU = 1, gridV = 1;
    int levels = 0;
    double elements = 1;
};

LayoutEstimate estimateLayout(const std::vector<Vec3>& v, double maxEdge, int target) {
    LayoutEstimate L;
    if (v.size() == 4) {
        if (maxEdge > 0.0) {
            L.gridU =
                piecesFor(std::max(glm::length(v[1] - v[0]), glm::length(v[2] - v[3])), maxEdge);
            L.gridV =
                piecesFor(std::max(glm::length(v[3] - v[0]), glm::length(v[2] - v[1])), maxEdge);
        } else {
            L.gridU = L.gridV = std::max(1.0, std::round(std::sqrt(double(target))));
        }
        L.elements = L.gridU * L.gridV;
        return L;
    }
    const double triangles = double(v.size()) - 2;
    if (maxEdge > 0.0) {
        double longest = 0.0;
        for (std::size_t t = 1; t + 1 < v.size(); ++t)
            longest = std::max({longest, glm::length(v[t] - v[0]), glm::length(v[t + 1] - v[t]),
                                glm::length(v[t + 1] - v[0])});
        while (L.levels < 64 && longest / std::ldexp(1.0, L.levels) > maxEdge * (1.0 + 1e-12))
            ++L.levels;
    } else {
        while (L.levels < 64 && triangles * std::ldexp(1.0, 2 * L.levels) < target) ++L.levels;
    }
    L.elements = triangles * std::ldexp(1.0, 2 * L.levels);
    return L;
}

void addElement(UniformMesh& m, int patch, std::initializer_list<std::uint32_t> ids) {
    for (std::uint32_t id : ids) m.corners.push_back(id);
    m.cornerOffset.push_back(std::uint32_t(m.corners.size()));
    m.patch.push_back(patch);
}

/// Elements of one fan triangle split `levels` times in the order that
/// locate() descends: children 0..2 at corners a, b, c, child 3 the middle
/// (inverted) one. Corners are integer lattice points (i, j) of the
/// triangle a + (i / N)(b - a) + (j / N)(c - a), N = 2^levels.
struct TriangleSplitter {
    UniformMesh& m;
    VertexWelder& welder;
    int group;
    int patch;
    Vec3 a, b, c;
    int N;
    std::vector<std::uint32_t> ids;  ///< welded vertex per lattice point

    std::uint32_t vertex(int i, int j) {
        std::uint32_t& id = ids[std::size_t(j) * (N + 1) + i];
        if (id == kNone)
            id = welder.weld(a + (double(i) / N) * (b - a) + (double(j) / N) * (c - a), group);
        return id;
    }
    using P = std::array<int, 2>;
    void split(P pa, P pb, P pc, int level) {
        if (level == 0) {
            addElement(m, patch,
                       {vertex(pa[0], pa[1]), vertex(pb[0], pb[1]), vertex(pc[0], pc[1])});
            return;
        }
        const P ab{(pa[0] + pb[0]) / 2, (pa[1] + pb[1]) / 2};
        const P bc{(pb[0] + pc[0]) / 2, (pb[1] + pc[1]) / 2};
        const P ca{(pc[0] + pa[0]) / 2, (pc[1] + pa[1]) / 2};
        split(pa, ab, ca, level - 1);
        split(ab, pb, bc, level - 1);
        split(ca, bc, pc, level - 1);
        split(bc, ca, ab, level - 1);
    }
};

/// Fills area and centroid, and builds the welded OpenMesh PolyMesh. A face
/// that OpenMesh refuses (a complex edge or vertex: three patches meeting at
/// an edge, or inconsistent orientation) gets its own copies of its vertices
/// there, while `corners` keeps the welded indices so that vertexValues()
/// still averages across it.
void finish(UniformMesh& m) {
    const std::size_t ne = m.size();
    m.area.resize(ne);
    m.centroid.resize(ne);
    for (std::size_t e = 0; e < ne; ++e) {
        const std::vector<Vec3> poly = m.polygon(e);
        m.area[e] = polygonArea(poly);
        m.centroid[e] = polygonCentroid(poly);
    }

    OpenMesh::PolyMesh_ArrayKernelT<> om;
    om.reserve(m.vertices.size(), 2 * m.corners.size(), ne);
    std::vector<OpenMesh::VertexHandle> vh;
    vh.reserve(m.vertices.size());
    for (const Vec3& v : m.vertices) vh.push_back(om.add_vertex({v.x, v.y, v.z}));
    const bool wasEnabled = omerr().is_enabled();
    omerr().disable();  // refusals are expected and handled below
    std::size_t duplicated = 0;
    std::vector<OpenMesh::VertexHandle> face;
    for (std::size_t e = 0; e < ne; ++e) {
        face.clear();
        for (std::uint32_t c = m.cornerOffset[e]; c < m.cornerOffset[e + 1]; ++c)
            face.push_back(vh[m.corners[c]]);
        if (om.add_face(face).is_valid()) continue;
        for (auto& h : face) {
            const OpenMesh::Vec3f p = om.point(h);  // a copy: add_vertex may reallocate
            h = om.add_vertex(p);
        }
        om.add_face(face);
        ++duplicated;
    }
    if (wasEnabled) omerr().enable();
    log().debug("uniform mesh: {} elements, {} welded vertices, {} non-manifold faces", ne,
                m.vertices.size(), duplicated);
}

/// Inverse of the bilinear map of a convex quad (2D) by Newton's method.
Vec2 inverseBilinear(const std::vector<Vec2>& q, Vec2 x) {
    double s = 0.5, t = 0.5;
    for (int it = 0; it < 20; ++it) {
        const Vec2 p =
            (1 - s) * (1 - t) * q[0] + s * (1 - t) * q[1] + s * t * q[2] + (1 - s) * t * q[3];
        const Vec2 ds = (1 - t) * (q[1] - q[0]) + t * (q[2] - q[3]);
        const Vec2 dt = (1 - s) * (q[3] - q[0]) + s * (q[2] - q[1]);
        const double det = cross2(ds, dt);
        if (det == 0.0) break;
        const Vec2 r = x - p;
        const double dS = cross2(r, dt) / det, dT = cross2(ds, r) / det;
        s += dS;
        t += dT;
        if (std::abs(dS) + std::abs(dT) < 1e-15) break;
    }
    return {s, t};
}

}  // namespace

std::vector<Vec3> UniformMesh::polygon(std::size_t e) const {
    std::vector<Vec3> out;
    out.reserve(cornerOffset[e + 1] - cornerOffset[e]);
    for (std::uint32_t c = cornerOffset[e]; c < cornerOffset[e + 1]; ++c)
        out.push_back(vertices[corners[c]]);
    return out;
}

int UniformMesh::locate(const Scene& scene, int p, Vec3 x) const {
    const std::uint32_t first = patchFirst[p], count = patchFirst[p + 1] - first;
    if (count <= 1) return int(first);
    const Patch& patch = scene.patches[p];
    const PatchLayout& L = layout[p];
    const Vec2 q = patch.frame.toLocal(x);
    if (L.kind == 0) {
        const Vec2 st = inverseBilinear(patch.local, q);
        const int i = std::clamp(int(std::floor(st.x * L.gridU)), 0, L.gridU - 1);
        const int j = std::clamp(int(std::floor(st.y * L.gridV)), 0, L.gridV - 1);
        return int(first) + j * L.gridU + i;
    }
    // The fan triangle whose smallest barycentric coordinate is largest (the
    // one containing q, or the nearest for a point just outside).
    const std::vector<Vec2>& v = patch.local;
    int best = 0;
    double bestMin = -kInf;
    std::array<double, 3> lambda{1, 0, 0};
    for (int t = 0; t < L.triangles; ++t) {
        const Vec2 a = v[0], b = v[t + 1], c = v[t + 2];
        const double area2 = cross2(b - a, c - a);
        const double lb = cross2(q - a, c - a) / area2, lc = cross2(b - a, q - a) / area2;
        const double la = 1.0 - lb - lc;
        const double mn = std::min({la, lb, lc});
        if (mn > bestMin) {
            bestMin = mn;
            best = t;
            lambda = {la, lb, lc};
        }
    }
    // Barycentric descent: the corner child k is where lambda_k >= 1/2; the
    // coordinates in a child follow from the midpoints by linearity.
    int index = best;
    auto [la, lb, lc] = lambda;
    for (int l = 0; l < L.levels; ++l) {
        int child;
        if (la >= 0.5) {
            child = 0;
            la = 2 * la - 1, lb = 2 * lb, lc = 2 * lc;
        } else if (lb >= 0.5) {
            child = 1;
            la = 2 * la, lb = 2 * lb - 1, lc = 2 * lc;
        } else if (lc >= 0.5) {
            child = 2;
            la = 2 * la, lb = 2 * lb, lc = 2 * lc - 1;
        } else {
            // Child 3 is (m_bc, m_ca, m_ab).
            child = 3;
            const double na = 1 - 2 * la, nb = 1 - 2 * lb, nc = 1 - 2 * lc;
            la = na, lb = nb, lc = nc;
        }
        index = 4 * index + child;
    }
    return int(first) + index;
}

std::vector<Color> UniformMesh::vertexValues(std::span<const Color> elementValues) const {
    HRAD_ASSERT(elementValues.size() >= size(), "{} values for {} elements", elementValues.size(),
                size());
    std::vector<Color> acc(vertices.size(), Color(0.0));
    std::vector<double> w(vertices.size(), 0.0);
    for (std::size_t e = 0; e < size(); ++e)
        for (std::uint32_t c = cornerOffset[e]; c < cornerOffset[e + 1]; ++c) {
            acc[corners[c]] += area[e] * elementValues[e];
            w[corners[c]] += area[e];
        }
    for (std::size_t i = 0; i < acc.size(); ++i)
        if (w[i] > 0.0) acc[i] /= w[i];
    return acc;
}

std::vector<int> smoothingGroups(const Scene& scene, double tolRelative) {
    const double tol = tolRelative * scene.diameter();
    std::vector<int> group(scene.patches.size());
    std::vector<int> firstOfGroup;
    for (std::size_t p = 0; p < scene.patches.size(); ++p) {
        const Patch& a = scene.patches[p];
        group[p] = -1;
        for (std::size_t g = 0; g < firstOfGroup.size() && group[p] < 0; ++g) {
            const Patch& b = scene.patches[firstOfGroup[g]];
            if (a.material == b.material && glm::dot(a.frame.n, b.frame.n) > 1.0 - 1e-9 &&
                std::abs(b.frame.height(a.frame.origin)) <= tol)
                group[p] = int(g);
        }
        if (group[p] < 0) {
            group[p] = int(firstOfGroup.size());
            firstOfGroup.push_back(int(p));
        }
    }
    return group;
}

UniformMesh buildUniformMesh(const Scene& scene, const UniformMeshOptions& opts) {
    UniformMesh m;
    m.cornerOffset.push_back(0);
    m.patchFirst.push_back(0);
    const double diameter = scene.diameter();
    VertexWelder welder(1e-9 * diameter, scene.bounds().lo);
    const std::vector<int> groups = smoothingGroups(scene);
    const double maxEdge = opts.maxEdge > 0.0           ? opts.maxEdge
                           : opts.maxEdgeRelative > 0.0 ? opts.maxEdgeRelative * diameter
                                                        : 0.0;
    const int target = std::max(1, opts.elementsPerPatch);

    // The whole budget up front, before any work or allocation.
    std::vector<LayoutEstimate> layouts;
    layouts.reserve(scene.patches.size());
    double total = 0.0, largest = 0.0;
    int largestPatch = 0;
    for (std::size_t pi = 0; pi < scene.patches.size(); ++pi) {
        layouts.push_back(estimateLayout(scene.patches[pi].vertices, maxEdge, target));
        total += layouts.back().elements;
        if (layouts.back().elements > largest) {
            largest = layouts.back().elements;
            largestPatch = int(pi);
        }
    }
    if (total > double(opts.maxElements))
        throw Error(fmt::format(
            "uniform mesh: {} would need {:.4g} elements ({:.4g} on patch {} alone), above the "
            "limit of {}: use a larger max edge or fewer elements per patch",
            maxEdge > 0.0 ? fmt::format("max edge {:g}", maxEdge)
                          : fmt::format("{} elements per patch", target),
            total, largest, largestPatch, opts.maxElements));

    for (std::size_t pi = 0; pi < scene.patches.size(); ++pi) {
        const Patch& patch = scene.patches[pi];
        const std::vector<Vec3>& v = patch.vertices;
        const int p = int(pi);
        const int g = groups[pi];
        UniformMesh::PatchLayout L;
        if (v.size() == 4) {
            L.kind = 0;
            L.gridU = int(layouts[pi].gridU);
            L.gridV = int(layouts[pi].gridV);
            std::vector<std::uint32_t> ids(std::size_t(L.gridU + 1) * (L.gridV + 1));
            for (int j = 0; j <= L.gridV; ++j)
                for (int i = 0; i <= L.gridU; ++i)
                    ids[std::size_t(j) * (L.gridU + 1) + i] =
                        welder.weld(bilinear(v, double(i) / L.gridU, double(j) / L.gridV), g);
            auto id = [&](int i, int j) { return ids[std::size_t(j) * (L.gridU + 1) + i]; };
            for (int j = 0; j < L.gridV; ++j)
                for (int i = 0; i < L.gridU; ++i)
                    addElement(m, p, {id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
        } else {
            L.kind = 1;
            L.triangles = int(v.size()) - 2;
            L.levels = layouts[pi].levels;
            const int N = 1 << L.levels;
            for (int t = 0; t < L.triangles; ++t) {
                TriangleSplitter ts{
                    m,
                    welder,
                    g,
                    p,
                    v[0],
                    v[t + 1],
                    v[t + 2],
                    N,
                    std::vector<std::uint32_t>(std::size_t(N + 1) * (N + 1), kNone)};
                ts.split({0, 0}, {N, 0}, {0, N}, L.levels);
            }
        }
        m.layout.push_back(L);
        m.patchFirst.push_back(std::uint32_t(m.patch.size()));
    }
    m.vertices = welder.takePoints();
    finish(m);
    return m;
}

UniformMesh patchMesh(const Scene& scene) {
    UniformMesh m;
    m.cornerOffset.push_back(0);
    m.patchFirst.push_back(0);
    VertexWelder welder(1e-9 * scene.diameter(), scene.bounds().lo);
    const std::vector<int> groups = smoothingGroups(scene);
    for (std::size_t pi = 0; pi < scene.patches.size(); ++pi) {
        const Patch& patch = scene.patches[pi];
        for (const Vec3& x : patch.vertices) m.corners.push_back(welder.weld(x, groups[pi]));
        m.cornerOffset.push_back(std::uint32_t(m.corners.size()));
        m.patch.push_back(int(pi));
        // One element per patch: locate() answers it without the layout.
        UniformMesh::PatchLayout L;
        L.kind = patch.vertices.size() == 4 ? 0 : 1;
        m.layout.push_back(L);
        m.patchFirst.push_back(std::uint32_t(m.patch.size()));
    }
    m.vertices = welder.takePoints();
    finish(m);
    return m;
}

}  // namespace hrad
