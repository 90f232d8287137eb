// The Galerkin basis's per-element bases and per-link coupling blocks
// (bases/galerkin_basis.h; Zatz 1993, sec. 4; Gortler et al. 1993).
//
// Coupling of receiver r and source s, K_ij = (1/A_r) int_r phi_i^r(x)
// int_s k(x, y) V(x, y) phi_j^s(y) dA_y dA_x:
//   - outer integral: (k+2) x (k+2) Gauss points on r (polynomial_basis.h);
//   - inner integral: s cut into (k+1) x (k+1) cells of its parameters
//     (sub-triangles of a triangle, and of each triangle of a polygon's
//     fan), each cell's exact unoccluded factor from
//     x by Lambert's formula times phi_j^s's mean over the cell. The
//     constant column j = 0 is then exact in x; near-singular pairs (shared
//     edges, contacts) need no special rule, as Lambert's formula is exact
//     however close x is;
//   - visibility: fully visible links 1; partly visible ones one shadow
//     ray per receiver point and source cell (to the cell's centroid);
//   - K_00 is the link's F (refinement.cpp), which the gather reads from
//     LinkSet::formFactor;
//   - of a pair, the smaller element is the receiver integrated, and the
//     larger's block is A_small / A_large times its transpose
//     (integratesOnQ); a near pair integrates both blocks, each on its
//     receiver's rule (isNear).
// The coefficient oracle's errors (couplingErrors) compare the irradiance
// such a block delivers with the same integral at a finer receiver rule.
// Clusters couple by F alone.
#include <hrad/core/lagrange_vtu.h>
#include <hrad/core/lambert_kernel.h>
#include <hrad/hierarchy/hierarchy_state.h>

#include "bases/galerkin_basis.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>

namespace hrad::hierarchy {

void HierarchyState::initElementBases(std::size_t first) {
    if (opts.basis == ElementBasis::Constant) return;
    const int k = int(opts.basis);
    const std::size_t n = std::size_t(basisSize(k)), nn = n * n, ne = std::size_t(tree.size());
    basisG.resize(ne * nn, 0.0);
    basisT.resize(ne * nn, 0.0);
    basisShape.resize(ne, BasisShape::Polygon);
    basisMoment.resize(ne * (n - 1), Vec2(0.0));
    // Shapes in id order (a parent's first).
    for (std::size_t e = first; e < ne; ++e) {
        if (tree.kind(int(e)) == ElementTree::Kind::Cluster) continue;
        const std::span<const Vec2> poly = tree.polygon2d(int(e));
        const int p = tree.parent(int(e));
        BasisShape s = shapeOf(poly);
        if (s == BasisShape::Tensor && p >= 0 &&
            !(basisShape[std::size_t(p)] == BasisShape::Tensor && tree.childCount(p) == 4))
            s = BasisShape::Polygon;
        basisShape[e] = s;
    }
    // G first (a child's T reads its parent's G, and parents come first).
    tbb::parallel_for(first, ne, [&](std::size_t e) {
        if (tree.kind(int(e)) == ElementTree::Kind::Cluster) {
            basisG[e * nn] = 1.0;
            return;
        }
        orthonormalize(basisShape[e], tree.polygon2d(int(e)), k, basisG.data() + e * nn);
        // First moments by a rule exact for degree k + 1.
        ElementRule r;
        elementRule(basisShape[e], tree.polygon2d(int(e)), k + 1, r);
        Vec2* mu = basisMoment.data() + e * (n - 1);
        std::fill(mu, mu + (n - 1), Vec2(0.0));
        double phi[kMaxBasisSize];
        for (std::size_t a = 0; a < r.weights.size(); ++a) {
            evaluateBasis(basisShape[e], k, basisG.data() + e * nn, r.params[a], phi);
            const Vec2 d = r.points[a] - local[e];
            for (std::size_t j = 1; j < n; ++j) mu[j - 1] += (r.weights[a] * phi[j]) * d;
        }
    });
    tbb::parallel_for(first, ne, [&](std::size_t e) {
        const int p = tree.parent(int(e));
        double* T = basisT.data() + e * nn;
        // A cluster has a mean only, and what it receives reaches a member
        // patch's root as a mean (HierarchyState::clusterIrradiance).
        if (p < 0 || tree.kind(p) == ElementTree::Kind::Cluster ||
            tree.kind(int(e)) == ElementTree::Kind::Cluster) {
            std::fill(T, T + nn, 0.0);
            T[0] = 1.0;
            return;
        }
        twoScale(basisShape[e], tree.polygon2d(int(e)), basisG.data() + e * nn,
                 basisShape[std::size_t(p)], tree.polygon2d(p), basisG.data() + std::size_t(p) * nn,
                 k, T);
    });
}

namespace {

/// Cells of an element's parameter domain, in world space, with the mean of
/// every basis function over each cell.
struct SourceCells {
    std::vector<std::array<Vec3, 4>> poly;  ///< quads, or triangles in the first 3
    std::vector<int> corners;
    std::vector<Vec3> centroid;
    std::vector<double> mean;  ///< cell c's phi_j mean at [c * n + j]
};

/// A few values kept per thread, the least recently used replaced: a
/// refined link's children share its other end, whose source cells and
/// receiver rule need not be made again (they are a function of the element,
/// which never changes once made within one HierarchyState::serial).
template <class Key, class Value>
struct SmallLru {
    struct Slot {
        Key key{};
        bool held = false;
        std::uint64_t used = 0;
        Value value;
    };
    std::array<Slot, 4> slots;
    std::uint64_t clock = 0;

    /// The value held for `key`, else the least recently used slot's, remade
    /// by make(value).
    template <class Make>
    Value& get(const Key& key, Make&& make) {
        Slot* lru = &slots[0];
        for (Slot& s : slots) {
            if (s.held && s.key == key) {
                s.used = ++clock;
                return s.value;
            }
            if (s.used < lru->used) lru = &s;
        }
        make(lru->value);
        lru->key = key;
        lru->held = true;
        lru->used = ++clock;
        return lru->value;
    }
};

/// Source cells of (state, element, degree, cell grid, flipped).
struct SourceCellKey {
    std::uint64_t state = 0;
    int e = -1, k = -1, g = -1;
    bool flipped = false;
    bool operator==(const SourceCellKey&) const = default;
};
using SourceCellCache = SmallLru<SourceCellKey, SourceCells>;

/// A receiver's rule of (state, element, degree, rule size): the rule, its
/// points in world space and the basis there.
struct ReceiverRuleKey {
    std::uint64_t state = 0;
    int e = -1, k = -1, m = -1;
    bool operator==(const ReceiverRuleKey&) const = default;
};
struct ReceiverRule {
    ElementRule rule;
    std::vector<Vec3> x;
    std::vector<double> phi;
};
using ReceiverRuleCache = SmallLru<ReceiverRuleKey, ReceiverRule>;

struct CoupleScratch {
    ElementRule rule;
    std::vector<Vec3> x;
    std::vector<double> phi, f, g;
    SourceCellCache cells;
    ReceiverRuleCache rules;
    std::vector<SegmentQuery> queries;
    std::vector<std::uint8_t> blocked;
    std::vector<Vec3> xLo;  ///< couplingErrors: the link rule's points
    std::vector<double> cornerPhi;  ///< couplingErrors: the basis at the receiver's corners
    std::vector<double> loWeights, loPhi;
};

/// `g` x `g` parameter cells of element e (flipped: wound the other way);
/// a polygon's are g x g sub-triangles of each triangle of its fan.
void sourceCells(const HierarchyState& st, int e, int k, int g, bool flipped, SourceCells& out) {
    const std::span<const Vec2> poly = st.tree.polygon2d(e);
    const BasisShape shape = st.basisShape[std::size_t(e)];
    const Frame& f = st.frame(e);
    const int n = basisSize(k);
    const double* G = st.basisG.data() + std::size_t(e) * std::size_t(n * n);
    out.poly.clear();
    out.corners.clear();
    out.centroid.clear();
    out.mean.clear();
    std::vector<Vec2> cell;
    ElementRule r;
    double phi[kMaxBasisSize];
    // A cell by its corners in the patch frame and in the element's
    // parameters.
    auto addCell = [&](std::span<const Vec2> points, std::span<const Vec2> params) {
        std::array<Vec3, 4> w{};
        const int m = int(points.size());
        for (int i = 0; i < m; ++i) w[std::size_t(i)] = f.toWorld(points[std::size_t(i)]);
        if (flipped) std::reverse(w.begin(), w.begin() + m);
        Vec3 c(0.0);
        for (int i = 0; i < m; ++i) c += w[std::size_t(i)];
        out.poly.push_back(w);
        out.corners.push_back(m);
        out.centroid.push_back(c / double(m));
        // phi's mean over the cell, by the cell's own rule mapped into the
        // element's parameters: affinely, or in a tensor quad bilinearly
        // from the cell's parameter rectangle (the element's bilinear map
        // restricted to it is the cell's own, so this is exact).
        elementRule(points, k + 1, r);
        const std::size_t base = out.mean.size();
        out.mean.resize(base + std::size_t(n), 0.0);
        for (std::size_t a = 0; a < r.weights.size(); ++a) {
            const Vec2 q = shape == BasisShape::Tensor
                               ? paramToPoint(BasisShape::Tensor, params, r.params[a])
                               : params[0] + r.params[a].x * (params[1] - params[0]) +
                                     r.params[a].y * (params[2] - params[0]);
            evaluateBasis(shape, k, G, q, phi);
            for (int j = 0; j < n; ++j) out.mean[base + std::size_t(j)] += r.weights[a] * phi[j];
        }
    };
    auto addParamCell = [&](std::span<const Vec2> params) {
        cell.clear();
        for (Vec2 st2 : params) cell.push_back(paramToPoint(shape, poly, st2));
        addCell(cell, params);
    };
    // Sub-triangles of triangle (a, b, c), given in the patch frame and in
    // the parameters.
    auto addTriangleCells = [&](const Vec2* x, const Vec2* q) {
        auto at = [&](const Vec2* v, int i, int j) {
            return v[0] + (double(i) / g) * (v[1] - v[0]) + (double(j) / g) * (v[2] - v[0]);
        };
        for (int b = 0; b < g; ++b)
            for (int a = 0; a + b < g; ++a) {
                const Vec2 up[3] = {at(x, a, b), at(x, a + 1, b), at(x, a, b + 1)};
                const Vec2 upq[3] = {at(q, a, b), at(q, a + 1, b), at(q, a, b + 1)};
                addCell(up, upq);
                if (a + b + 1 < g) {
                    const Vec2 down[3] = {at(x, a + 1, b), at(x, a + 1, b + 1), at(x, a, b + 1)};
                    const Vec2 downq[3] = {at(q, a + 1, b), at(q, a + 1, b + 1), at(q, a, b + 1)};
                    addCell(down, downq);
                }
            }
    };
    if (shape == BasisShape::Tensor) {
        for (int b = 0; b < g; ++b)
            for (int a = 0; a < g; ++a) {
                const double s0 = -1.0 + 2.0 * a / g, s1 = -1.0 + 2.0 * (a + 1) / g;
                const double t0 = -1.0 + 2.0 * b / g, t1 = -1.0 + 2.0 * (b + 1) / g;
                const Vec2 c[4] = {{s0, t0}, {s1, t0}, {s1, t1}, {s0, t1}};
                addParamCell(c);
            }
    } else if (shape == BasisShape::Triangle) {
        const Vec2 q[3] = {{0.0, 0.0}, {1.0, 0.0}, {0.0, 1.0}};
        addTriangleCells(poly.data(), q);
    } else {
        std::vector<Vec2> q(poly.size());
        for (std::size_t i = 0; i < poly.size(); ++i) q[i] = pointToParam(shape, poly, poly[i]);
        for (std::size_t i = 1; i + 1 < poly.size(); ++i) {
            const Vec2 x[3] = {poly[0], poly[i], poly[i + 1]};
            const Vec2 qq[3] = {q[0], q[i], q[i + 1]};
            addTriangleCells(x, qq);
        }
    }
}

/// sourceCells(st, e, k, g, flipped), from `cache` when it holds them.
const SourceCells& cachedSourceCells(const HierarchyState& st, int e, int k, int g, bool flipped,
                                     SourceCellCache& cache) {
    return cache.get({st.serial, e, k, g, flipped},
                     [&](SourceCells& cells) { sourceCells(st, e, k, g, flipped, cells); });
}

bool hasBasis(const HierarchyState& st, int e) {
    return st.tree.kind(e) != ElementTree::Kind::Cluster;
}

}  // namespace

namespace {

std::uint64_t pairKey(const Interaction& c) {
    return std::uint64_t(std::uint32_t(c.p)) << 32 | std::uint32_t(c.q);
}

}  // namespace

void HierarchyState::CouplingCache::store(std::span<const Interaction> pairs,
                                          CouplingBlocks&& b) {
    if (!entries.empty())
        for (const Interaction& c : pairs) reused += find(c).empty() ? 0 : 1;
    entries.clear();
    blocks = std::move(b);
    if (blocks.at.empty()) return;
    entries.reserve(pairs.size());
    for (std::size_t i = 0; i < pairs.size(); ++i)
        entries.push_back({pairKey(pairs[i]), pairs[i].vis, std::uint32_t(i)});
    std::sort(entries.begin(), entries.end(),
              [](const Entry& a, const Entry& b) { return a.key < b.key; });
}

std::span<const float> HierarchyState::CouplingCache::find(const Interaction& c) const {
    const std::uint64_t key = pairKey(c);
    const auto it = std::lower_bound(entries.begin(), entries.end(), key,
                                     [](const Entry& e, std::uint64_t k) { return e.key < k; });
    if (it == entries.end() || it->key != key || it->vis != c.vis) return {};
    return blocks.of(it->pair);
}

namespace {

/// The orientation in which {p, q} was evaluated (refinement.cpp): each
/// normal, and whether each polygon is wound the other way (a two-sided
/// element whose back faces the other).
struct PairOrientation {
    Vec3 np, nq;
    bool flipP = false, flipQ = false;
};

PairOrientation orientation(const HierarchyState& st, int p, int q) {
    const ElementTree& t = st.tree;
    const Frame& fp = st.frame(p);
    const Frame& fq = st.frame(q);
    PairOrientation o{fp.n, fq.n};
    if (st.isTwoSided(p) && glm::dot(t.centroid(q) - fp.origin, o.np) < 0.0) {
        o.np = -o.np;
        o.flipP = true;
    }
    if (st.isTwoSided(q) && glm::dot(t.centroid(p) - fq.origin, o.nq) < 0.0) {
        o.nq = -o.nq;
        o.flipQ = true;
    }
    return o;
}

/// Receiver r's `m` x `m` rule (sc.rule), its points in world space (sc.x)
/// and its basis functions there (sc.phi, n per point).
/// Whether {p, q}'s block is integrated with q as the receiver (its rule's
/// points, p's cells) and p's block taken from it by reciprocity, A_q / A_p
/// times its transpose: where q is the smaller element. The receiver rule's
/// error, a few points on an element whose integrand peaks near the other
/// (a small element standing on a large one), is multiplied by the larger
/// area over the smaller in the block derived by reciprocity; on the smaller
/// receiver it is divided by it.
bool integratesOnQ(const HierarchyState& st, const Interaction& c) {
    return st.tree.area(c.q) < st.tree.area(c.p);
}

/// Whether {p, q} is near: its elements' centroids closer than four times
/// the sum of their radii. A near pair's larger element is integrated on
/// its own rule too, not given the transpose of the smaller's block. The transpose
/// takes the larger's basis functions by their means over its (k+1) x (k+1)
/// source cells, while the kernel of a near pair varies across a cell (at a
/// crease, from the shared edge to the cell's far side, by the same ratio
/// at every level of the hierarchy: the error does not shrink with
/// refinement). On its own rule every receiver sees the point factors of
/// all of its sources at the same points, so that their slopes cancel
/// where the kernel sums to a constant (the closed furnace); the near
/// pair's two blocks are then reciprocal to the rule's accuracy, not
/// exactly (K_00, F, stays exact).
bool isNear(const HierarchyState& st, const Interaction& c) {
    const double d = glm::length(st.tree.centroid(c.p) - st.tree.centroid(c.q));
    return d < 4.0 * (st.nodeRadius(c.p) + st.nodeRadius(c.q));
}

void receiverPoints(const HierarchyState& st, int r, int k, int m, CoupleScratch& sc) {
    const ReceiverRule& held = sc.rules.get({st.serial, r, k, m}, [&](ReceiverRule& out) {
        const int n = basisSize(k);
        const std::size_t nn = std::size_t(n * n);
        const Frame& fr = st.frame(r);
        const BasisShape shape = st.basisShape[std::size_t(r)];
        elementRule(shape, st.tree.polygon2d(r), m, out.rule);
        const std::size_t np = out.rule.weights.size();
        out.x.resize(np);
        out.phi.resize(np * std::size_t(n));
        const double* G = st.basisG.data() + std::size_t(r) * nn;
        for (std::size_t a = 0; a < np; ++a) {
            out.x[a] = fr.toWorld(out.rule.points[a]);
            evaluateBasis(shape, k, G, out.rule.params[a], out.phi.data() + a * std::size_t(n));
        }
    });
    sc.rule.params.assign(held.rule.params.begin(), held.rule.params.end());
    sc.rule.points.assign(held.rule.points.begin(), held.rule.points.end());
    sc.rule.weights.assign(held.rule.weights.begin(), held.rule.weights.end());
    sc.x.assign(held.x.begin(), held.x.end());
    sc.phi.assign(held.phi.begin(), held.phi.end());
}

/// sc.g[a * n + j] = int_s k V phi_j^s dA at receiver point sc.x[a] (normal
/// nr): source s (normal ns, wound the other way if flipS) cut into `g` x `g`
/// cells, each cell's exact unoccluded factor times phi_j's mean over it;
/// with `partial`, one shadow ray per point and cell (to its centroid).
void sourceIntegrals(const HierarchyState& st, int r, int s, Vec3 nr, Vec3 ns, bool flipS,
                     bool partial, int k, int g, CoupleScratch& sc) {
    const int n = basisSize(k);
    const std::size_t m = sc.x.size();
    const SourceCells& cells = cachedSourceCells(st, s, k, g, flipS, sc.cells);
    const std::size_t nc = cells.poly.size();
    if (partial) {
        sc.queries.resize(m * nc);
        for (std::size_t a = 0; a < m; ++a)
            for (std::size_t cc = 0; cc < nc; ++cc)
                sc.queries[a * nc + cc] =
                    SegmentQuery{sc.x[a], cells.centroid[cc], st.tree.patch(r), st.tree.patch(s)};
        sc.blocked.assign(m * nc, 0);
        st.vis.occluded(sc.queries, sc.blocked);
    }
    std::vector<double>& G = sc.g;
    G.assign(m * std::size_t(n), 0.0);
    sc.f.resize(m);
    for (std::size_t cc = 0; cc < nc; ++cc) {
        const std::span<const Vec3> cell(cells.poly[cc].data(), std::size_t(cells.corners[cc]));
        lambertFormFactors(LambertSource(cell, ns), sc.x.data(), m, nr, sc.f.data());
        const double* mean = cells.mean.data() + cc * std::size_t(n);
        for (std::size_t a = 0; a < m; ++a) {
            if (partial && sc.blocked[a * nc + cc]) continue;
            for (int j = 0; j < n; ++j) G[a * n + j] += sc.f[a] * mean[j];
        }
    }
}

/// The block K_ij = sum_a w_a phi_i(x_a) g_j(x_a) from receiverPoints and
/// sourceIntegrals, in doubles (K[0] as computed, not F).
void blockFromPoints(const CoupleScratch& sc, int n, double* K) {
    const std::size_t m = sc.rule.weights.size();
    for (int ii = 0; ii < n; ++ii)
        for (int j = 0; j < n; ++j) {
            double s = 0.0;
            for (std::size_t a = 0; a < m; ++a)
                s += sc.rule.weights[a] * sc.phi[a * n + ii] * sc.g[a * n + j];
            K[ii * n + j] = s;
        }
}

/// Appends receiver r's corners, pulled by kCornerInset toward its centroid
/// (Lambert's factor is 0 on a source's plane, so a corner on the line a
/// receiver shares with its source would read 0 there), to sc.x, and the
/// basis there to sc.cornerPhi; returns their count.
constexpr double kCornerInset = 0.01;
std::size_t appendCorners(const HierarchyState& st, int r, int k, CoupleScratch& sc) {
    const int n = basisSize(k);
    const std::span<const Vec2> poly = st.tree.polygon2d(r);
    const BasisShape shape = st.basisShape[std::size_t(r)];
    const double* G = st.basisG.data() + std::size_t(r) * std::size_t(n * n);
    const Frame& fr = st.frame(r);
    const Vec2 c = st.local[std::size_t(r)];
    sc.cornerPhi.resize(poly.size() * std::size_t(n));
    for (std::size_t v = 0; v < poly.size(); ++v) {
        const Vec2 x = poly[v] + kCornerInset * (c - poly[v]);
        sc.x.push_back(fr.toWorld(x));
        evaluateBasis(shape, k, G, pointToParam(shape, poly, x), sc.cornerPhi.data() + v * n);
    }
    return poly.size();
}

thread_local CoupleScratch tErrorScratch;

}  // namespace

void GalerkinBasis::couplePairs(const HierarchyState& st, std::span<const Interaction> pairs,
                                HierarchyState::CouplingBlocks& out) {
    const int k = int(st.opts.basis);
    const int n = basisSize(k);
    const std::size_t nn = std::size_t(n * n);
    // One block per pair, two for a near one (p's, then q's).
    out.at.assign(pairs.size() + 1, 0);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, pairs.size(), 4096), [&](const auto& r) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
            const Interaction& c = pairs[i];
            const bool coupled =
                c.p != c.q && hasBasis(st, c.p) && hasBasis(st, c.q) && c.F > 0.f;
            out.at[i + 1] = coupled && isNear(st, c) ? 2 * nn : nn;
        }
    });
    for (std::size_t i = 0; i < pairs.size(); ++i) out.at[i + 1] += out.at[i];
    out.data.assign(out.at.back(), 0.f);
    tbb::enumerable_thread_specific<CoupleScratch> scratch;
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, pairs.size(), 16),
        [&](const tbb::blocked_range<std::size_t>& range) {
            CoupleScratch& sc = scratch.local();
            double Kd[kMaxBasisSize * kMaxBasisSize];
            for (std::size_t i = range.begin(); i != range.end(); ++i) {
                const Interaction& c = pairs[i];
                const int p = c.p, q = c.q;
                if (p == q || !hasBasis(st, p) || !hasBasis(st, q) || !(c.F > 0.f)) continue;
                float* K = out.data.data() + out.at[i];
                const std::size_t size = out.at[i + 1] - out.at[i];
                if (const std::span<const float> cached = st.couplingCache.find(c);
                    cached.size() == size) {
                    std::copy(cached.begin(), cached.end(), K);
                    K[0] = c.F;
                    if (size == 2 * nn)
                        K[nn] = float(double(c.F) * st.tree.area(p) / st.tree.area(q));
                    continue;
                }
                const PairOrientation o = orientation(st, p, q);
                const bool partial = c.vis == std::uint8_t(LinkVisibility::Partial);
                if (size == 2 * nn) {
                    // Near: each side on its own rule.
                    receiverPoints(st, p, k, k + 2, sc);
                    sourceIntegrals(st, p, q, o.np, o.nq, o.flipQ, partial, k, k + 1, sc);
                    blockFromPoints(sc, n, Kd);
                    for (std::size_t a = 0; a < nn; ++a) K[a] = float(Kd[a]);
                    K[0] = c.F;
                    receiverPoints(st, q, k, k + 2, sc);
                    sourceIntegrals(st, q, p, o.nq, o.np, o.flipP, partial, k, k + 1, sc);
                    blockFromPoints(sc, n, Kd);
                    for (std::size_t a = 0; a < nn; ++a) K[nn + a] = float(Kd[a]);
                    K[nn] = float(double(c.F) * st.tree.area(p) / st.tree.area(q));
                    continue;
                }
                const bool onQ = integratesOnQ(st, c);
                const int r = onQ ? q : p, s = onQ ? p : q;
                receiverPoints(st, r, k, k + 2, sc);
                sourceIntegrals(st, r, s, onQ ? o.nq : o.np, onQ ? o.np : o.nq,
                                onQ ? o.flipP : o.flipQ, partial, k, k + 1, sc);
                blockFromPoints(sc, n, Kd);
                if (onQ) {
                    // p receives A_q / A_p times the transpose of q's block.
                    const double aqp = st.tree.area(q) / st.tree.area(p);
                    for (int i = 0; i < n; ++i)
                        for (int j = 0; j < n; ++j) K[i * n + j] = float(aqp * Kd[j * n + i]);
                } else {
                    for (std::size_t a = 0; a < nn; ++a) K[a] = float(Kd[a]);
                }
                K[0] = c.F;
            }
        });
}

namespace {

/// GalerkinBasis::couplingErrors with the block integrated on p's rule.
void couplingErrorsOnP(const HierarchyState& st, const Interaction& c, float* out,
                       GalerkinBasis::StopAfterP stop) {
    const int k = int(st.opts.basis);
    const int n = basisSize(k);
    const int p = c.p, q = c.q;
    std::fill(out, out + 4, 0.f);
    if (p == q || !hasBasis(st, p) || !hasBasis(st, q) || !(c.F > 0.f)) return;
    CoupleScratch& sc = tErrorScratch;
    const PairOrientation o = orientation(st, p, q);
    const bool partial = c.vis == std::uint8_t(LinkVisibility::Partial);
    const double apq = st.tree.area(p) / st.tree.area(q);
    // The residual of the block K(r) (n x n, as the link delivers it to r) at
    // the receiver points [first, end) of sc: E_j, the RMS of
    // g_j - sum_i K(r)_ij phi_i with the rule's weights `w`. Towards p, K(p)
    // is K; towards q, apq times K's transpose, or a near pair's own block
    // of q, Kq.
    double K[kMaxBasisSize * kMaxBasisSize], Kq[kMaxBasisSize * kMaxBasisSize];
    const bool near = isNear(st, c);
    // With corners (coefficientCornerWeight > 0), the `corners` points after
    // the rule's, with the basis in sc.cornerPhi, add their mean square.
    const double cornerWeight = st.opts.coefficientCornerWeight;
    auto residual = [&](bool towardsP, std::size_t first, const std::vector<double>& w,
                        const std::vector<double>& phi, std::size_t corners, float* e) {
        double e0 = 0.0, e1 = 0.0;
        auto at = [&](std::size_t row, const double* ph, int j) {
            double h = 0.0;
            for (int i = 0; i < n; ++i)
                h += (towardsP ? K[i * n + j]
                       : near  ? Kq[i * n + j]
                               : apq * K[j * n + i]) *
                     ph[i];
            return sc.g[row * n + j] - h;
        };
        for (int j = 0; j < n; ++j) {
            double sq = 0.0;
            for (std::size_t a = 0; a < w.size(); ++a) {
                const double d = at(first + a, phi.data() + a * n, j);
                sq += w[a] * d * d;
            }
            if (corners > 0) {
                double c = 0.0;
                for (std::size_t v = 0; v < corners; ++v) {
                    const double d = at(first + w.size() + v, sc.cornerPhi.data() + v * n, j);
                    c += d * d;
                }
                sq += cornerWeight * c / double(corners);
            }
            const double rms = std::sqrt(sq);
            if (j == 0)
                e0 = rms;
            else
                e1 = std::max(e1, rms);
        }
        e[0] = float(e0);
        e[1] = float(e1);
    };
    // p's points of the link's rule ((k+2) x (k+2), as couplePairs) and,
    // if p gathers, of the finer one ((k+3) x (k+3)), against q's cells in
    // one batch: the first give the block K the link delivers (K_00 = F),
    // the others its residual over p.
    receiverPoints(st, p, k, k + 2, sc);
    const std::size_t mLo = sc.rule.weights.size();
    std::vector<double>& loW = sc.loWeights;
    std::vector<double>& loPhi = sc.loPhi;
    loW = sc.rule.weights;
    loPhi = sc.phi;
    sc.xLo = sc.x;
    std::size_t cornersP = 0;
    if (st.gathers(p)) {
        receiverPoints(st, p, k, k + 3, sc);
        sc.x.insert(sc.x.begin(), sc.xLo.begin(), sc.xLo.end());
        if (cornerWeight > 0.0) cornersP = appendCorners(st, p, k, sc);
    }
    sourceIntegrals(st, p, q, o.np, o.nq, o.flipQ, partial, k, k + 1, sc);
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
            double v = 0.0;
            for (std::size_t a = 0; a < mLo; ++a) v += loW[a] * loPhi[a * n + i] * sc.g[a * n + j];
            K[i * n + j] = v;
        }
    K[0] = double(c.F);
    if (st.gathers(p)) {
        residual(true, mLo, sc.rule.weights, sc.phi, cornersP, out);
        if (stop && stop(st, p, q, out)) return;
    }
    // q receives A_p / A_q times the transpose, or if near its own block
    // (couplePairs) from its link rule's points; its residual at q's finer
    // rule against p's cells.
    if (st.gathers(q)) {
        std::size_t first = 0;
        if (near) {
            receiverPoints(st, q, k, k + 2, sc);
            first = sc.rule.weights.size();
            loW = sc.rule.weights;
            loPhi = sc.phi;
            sc.xLo = sc.x;
        }
        receiverPoints(st, q, k, k + 3, sc);
        if (near) sc.x.insert(sc.x.begin(), sc.xLo.begin(), sc.xLo.end());
        const std::size_t cornersQ = cornerWeight > 0.0 ? appendCorners(st, q, k, sc) : 0;
        sourceIntegrals(st, q, p, o.nq, o.np, o.flipP, partial, k, k + 1, sc);
        if (near) {
            for (int i = 0; i < n; ++i)
                for (int j = 0; j < n; ++j) {
                    double v = 0.0;
                    for (std::size_t a = 0; a < first; ++a)
                        v += loW[a] * loPhi[a * n + i] * sc.g[a * n + j];
                    Kq[i * n + j] = v;
                }
            Kq[0] = double(c.F) * apq;
        }
        residual(false, first, sc.rule.weights, sc.phi, cornersQ, out + 2);
    }
}

}  // namespace

void GalerkinBasis::couplingErrors(const HierarchyState& st, const Interaction& c, float* out,
                                   StopAfterP stop) {
    if (!integratesOnQ(st, c)) {
        couplingErrorsOnP(st, c, out, stop);
        return;
    }
    // The block as couplePairs makes it: on q's rule, so q's side first.
    Interaction m = c;
    std::swap(m.p, m.q);
    m.F = float(double(c.F) * st.tree.area(c.p) / st.tree.area(c.q));
    float e[4];
    couplingErrorsOnP(st, m, e, stop);
    out[0] = e[2];
    out[1] = e[3];
    out[2] = e[0];
    out[3] = e[1];
}

CouplingResidual HierarchyState::couplingResidual(std::uint32_t l, int receiverRule,
                                                  int sourceCells) const {
    CouplingResidual out;
    if (opts.basis == ElementBasis::Constant) return out;
    const int k = int(opts.basis);
    const int n = basisSize(k);
    const int r = links.receiver[l], s = links.source[l];
    if (r == s || !hasBasis(*this, r) || !hasBasis(*this, s)) return out;
    CoupleScratch sc;
    const PairOrientation o = orientation(*this, r, s);
    receiverPoints(*this, r, k, receiverRule, sc);
    sourceIntegrals(*this, r, s, o.np, o.nq, o.flipQ,
                    links.visibility[l] == std::uint8_t(LinkVisibility::Partial), k, sourceCells,
                    sc);
    const float* K = links.couplingOf(l);
    auto Kij = [&](int i, int j) {
        return i == 0 && j == 0 ? double(links.formFactor[l]) : double(K[i * n + j]);
    };
    out.E.assign(std::size_t(n), 0.0);
    const Color* b = bCoef(s);
    Color weighted(0.0);
    for (std::size_t a = 0; a < sc.rule.weights.size(); ++a) {
        Color d(0.0);
        for (int j = 0; j < n; ++j) {
            double h = 0.0;
            for (int i = 0; i < n; ++i) h += Kij(i, j) * sc.phi[a * std::size_t(n) + i];
            const double e = sc.g[a * std::size_t(n) + j] - h;
            out.E[std::size_t(j)] += sc.rule.weights[a] * e * e;
            d += e * (j == 0 ? B[s] : b[j - 1]);
        }
        weighted += sc.rule.weights[a] * d * d;
    }
    for (double& e : out.E) e = std::sqrt(e);
    out.weighted = std::sqrt(maxComponent(weighted));
    double maxE = 0.0;
    Color sumB(0.0), sumEB = out.E[0] * glm::abs(B[s]);
    for (int j = 1; j < n; ++j) {
        maxE = std::max(maxE, out.E[std::size_t(j)]);
        sumB += glm::abs(b[j - 1]);
        sumEB += out.E[std::size_t(j)] * glm::abs(b[j - 1]);
    }
    out.oracleBound = maxComponent(out.E[0] * glm::abs(B[s]) + maxE * sumB);
    out.bound = maxComponent(sumEB);
    return out;
}

}  // namespace hrad::hierarchy

namespace hrad::hierarchy {

LagrangeMesh HierarchyState::lagrangeMesh(int depth) const {
    LagrangeMesh m;
    const int k = std::max(1, int(opts.basis));
    m.degree = k;
    if (opts.basis == ElementBasis::Constant) return m;
    const int n = basisSize(k);
    const std::size_t nn = std::size_t(n * n);
    std::vector<Color> value;
    std::vector<double> patchId, elementId, level;
    double phi[kMaxBasisSize];
    // One cell per tensor quad or triangle; a polygon's P_k field is exact on
    // Lagrange triangles, one per triangle of its fan.
    auto addCell = [&](int e, bool quad, std::span<const Vec2> cellPoly) {
        const BasisShape shape = basisShape[std::size_t(e)];
        const std::span<const Vec2> poly = tree.polygon2d(e);
        const int nodes = quad ? (k + 1) * (k + 1) : (k + 1) * (k + 2) / 2;
        const std::size_t base = m.points.size();
        m.points.resize(base + std::size_t(nodes));
        value.resize(base + std::size_t(nodes));
        const double* G = basisG.data() + std::size_t(e) * nn;
        const Frame& f = frame(e);
        for (int j = 0; j <= k; ++j)
            for (int i = 0; i <= (quad ? k : k - j); ++i) {
                Vec2 st = quad ? Vec2(-1.0 + 2.0 * i / k, -1.0 + 2.0 * j / k)
                               : Vec2(double(i) / k, double(j) / k);
                const std::size_t v = base + std::size_t(quad ? lagrangeQuadNode(i, j, k)
                                                              : lagrangeTriangleNode(i, j, k));
                const Vec2 x = paramToPoint(cellPoly, st);
                if (shape == BasisShape::Polygon) st = pointToParam(shape, poly, x);
                m.points[v] = f.toWorld(x);
                evaluateBasis(shape, k, G, st, phi);
                Color b = B[e];
                for (int c = 1; c < n; ++c) b += phi[c] * bCoef(e)[c - 1];
                value[v] = b;
            }
        for (int v = 0; v < nodes; ++v)
            m.connectivity.push_back(std::uint32_t(base) + std::uint32_t(v));
        m.offsets.push_back(std::uint32_t(m.connectivity.size()));
        m.quad.push_back(quad ? 1 : 0);
        patchId.push_back(tree.patch(e));
        elementId.push_back(e);
        level.push_back(tree.level(e));
    };
    // The cut: each leaf, or its ancestor at `depth` where it is deeper (the
    // ancestor's coefficients are its leaves' pulled field, the L2
    // projection onto its own basis), each once, in the order of the leaves.
    // No cell reaches above an element that holds hidden area (the floor
    // under a block, cut off along the contact): its projection would
    // average the black hidden part into the lit floor beside it, which is
    // all that is seen of it.
    std::vector<int> cut;
    std::vector<char> taken(std::size_t(tree.size()), 0);
    for (int e : tree.leaves()) {
        if (!hasBasis(*this, e)) continue;
        if (depth >= 0)
            while (tree.level(e) > depth && tree.parent(e) >= 0 &&
                   hasBasis(*this, tree.parent(e)) && !holdsHidden(tree.parent(e)))
                e = tree.parent(e);
        if (taken[std::size_t(e)]) continue;
        taken[std::size_t(e)] = 1;
        cut.push_back(e);
    }
    for (int e : cut) {
        const std::span<const Vec2> poly = tree.polygon2d(e);
        if (basisShape[std::size_t(e)] != BasisShape::Polygon) {
            addCell(e, poly.size() == 4, poly);
            continue;
        }
        for (std::size_t i = 1; i + 1 < poly.size(); ++i) {
            const Vec2 tri[3] = {poly[0], poly[i], poly[i + 1]};
            addCell(e, false, tri);
        }
    }
    m.pointData.push_back(DataArray::colors("radiosity", value));
    m.cellData.push_back(DataArray::scalar("patch_id", std::move(patchId)));
    m.cellData.push_back(DataArray::scalar("element_id", std::move(elementId)));
    m.cellData.push_back(DataArray::scalar("level", std::move(level)));
    return m;
}

}  // namespace hrad::hierarchy
