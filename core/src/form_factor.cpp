// Form-factor kernels: Lambert's closed form, Gauss quadrature over polygons,
// adaptive area-to-area integration, stratified visibility and Monte Carlo.
// The hemicube lives in hemicube.cpp.
#include <hrad/core/error.h>
#include <hrad/core/form_factor.h>
#include <hrad/core/polygon.h>
#include <hrad/core/segment_distance.h>
#include <hrad/core/visibility.h>
#include <hrad/core/weighted_visibility.h>

#include <array>
#include <cmath>
#include <numeric>

namespace hrad {

namespace {

// ---------------------------------------------------------------------------
// Gauss-Legendre rules on [0, 1].

constexpr int kMaxGaussOrder = 32;

struct GaussRule1d {
    std::array<double, kMaxGaussOrder> x{}, w{};
};

std::array<GaussRule1d, kMaxGaussOrder + 1> buildGaussTable() {
    // Roots of P_n by Newton's method from Tricomi's initial guess; weights
    // 2 / ((1 - x^2) P_n'(x)^2) (Abramowitz and Stegun 25.4.29).
    std::array<GaussRule1d, kMaxGaussOrder + 1> table{};
    for (int n = 1; n <= kMaxGaussOrder; ++n) {
        for (int i = 0; i < n; ++i) {
            double x = std::cos(kPi * (i + 0.75) / (n + 0.5));
            double dp = 1.0;
            for (int it = 0; it < 100; ++it) {
                double p0 = 1.0, p1 = x;
                for (int k = 2; k <= n; ++k) {
                    const double p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
                    p0 = p1;
                    p1 = p2;
                }
                // n == 1: P_1 = x, P_0 = 1.
                const double pn = p1, pn1 = n == 1 ? 1.0 : p0;
                dp = n * (x * pn - pn1) / (x * x - 1.0);
                const double dx = pn / dp;
                x -= dx;
                if (std::abs(dx) < 1e-16) break;
            }
            // Recompute the derivative at the converged root.
            {
                double p0 = 1.0, p1 = x;
                for (int k = 2; k <= n; ++k) {
                    const double p2 = ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k;
                    p0 = p1;
                    p1 = p2;
                }
                const double pn1 = n == 1 ? 1.0 : p0;
                dp = n * (x * p1 - pn1) / (x * x - 1.0);
            }
            table[n].x[i] = 0.5 * (1.0 - x);  // ascending on [0, 1]
            table[n].w[i] = 1.0 / ((1.0 - x * x) * dp * dp);
        }
    }
    return table;
}

const GaussRule1d& gaussRule(int n) {
    static const std::array<GaussRule1d, kMaxGaussOrder + 1> table = buildGaussTable();
    HRAD_ASSERT(n >= 1 && n <= kMaxGaussOrder, "Gauss order {} outside [1, {}]", n, kMaxGaussOrder);
    return table[n];
}

// ---------------------------------------------------------------------------
// Lambert's formula.

inline Vec3 unitOrZero(Vec3 v) {
    const double l = glm::length(v);
    return l > 0.0 ? v / l : Vec3(0.0);
}

/// Signed sum of gamma_i n . (R_i x R_i+1) / |R_i x R_i+1| over the edges.
/// The angle gamma_i comes from atan2(|a x b|, a . b) of the unit vectors,
/// which stays accurate for nearly parallel and nearly opposite edge rays,
/// where acos(a . b) loses half the digits.
inline double lambertSum(Vec3 p, Vec3 n, std::span<const Vec3> poly) {
    const std::size_t k = poly.size();
    double sum = 0.0;
    const Vec3 first = unitOrZero(poly[0] - p);
    Vec3 a = first;
    for (std::size_t i = 0; i < k; ++i) {
        const Vec3 b = i + 1 < k ? unitOrZero(poly[i + 1] - p) : first;
        const Vec3 c = glm::cross(a, b);
        const double s = glm::length(c);
        if (s > 0.0) sum += std::atan2(s, glm::dot(a, b)) * glm::dot(n, c) / s;
        a = b;
    }
    return sum;
}

}  // namespace

void gaussLegendre(int n, double* nodes, double* weights) {
    const GaussRule1d& g = gaussRule(n);
    for (int i = 0; i < n; ++i) {
        nodes[i] = 2.0 * g.x[i] - 1.0;
        weights[i] = 2.0 * g.w[i];
    }
}

double pointPolygonFormFactor(Vec3 p, Vec3 n, std::span<const Vec3> poly, Vec3 sn, bool twoSided) {
    const std::size_t k = poly.size();
    if (k < 3) return 0.0;
    const double h = glm::dot(p - poly[0], sn);
    if (!(h > 0.0) && !(twoSided && h < 0.0)) return 0.0;  // one-sided, in-plane or NaN

    // Clip to the receiver's upper hemisphere, a tiny distance above its
    // tangent plane. The offset is relative to the point's distance |h| from
    // the source's plane, a lower bound on its distance to the source, so the
    // slice it removes subtends a negligible angle even for points next to
    // the source's edge (the shared-edge singularity); no edge ray R_i can
    // vanish since the whole source lies at distance >= |h|.
    double hmin = kInf, hmax = -kInf;
    for (const Vec3& v : poly) {
        const double hv = glm::dot(v - p, n);
        hmin = std::min(hmin, hv);
        hmax = std::max(hmax, hv);
    }
    const double offset = 1e-10 * std::abs(h);
    if (hmax <= offset) return 0.0;
    double sum;
    if (hmin >= offset) {
        sum = lambertSum(p, n, poly);
    } else {
        // Clip to dot(x - p, n) >= offset (Sutherland-Hodgman) into a stack
        // buffer: this runs inside every quadrature and oracle loop.
        constexpr std::size_t kSmall = 32;
        std::array<Vec3, kSmall> buf;
        std::vector<Vec3> big;
        Vec3* out = buf.data();
        if (poly.size() + 1 > kSmall) {
            big.resize(poly.size() + 1);
            out = big.data();
        }
        std::size_t m = 0;
        for (std::size_t i = 0; i < poly.size(); ++i) {
            const Vec3 a = poly[i], b = poly[(i + 1) % poly.size()];
            const double da = glm::dot(a - p, n) - offset, db = glm::dot(b - p, n) - offset;
            if (da >= 0.0) out[m++] = a;
            if ((da >= 0.0) != (db >= 0.0)) out[m++] = a + (da / (da - db)) * (b - a);
        }
        if (m < 3) return 0.0;
        sum = lambertSum(p, n, std::span<const Vec3>(out, m));
    }
    // Seen from the front, a polygon counter-clockwise about its normal
    // gives a negative sum (R_i x R_i+1 points away from the receiver).
    const double f = (h > 0.0 ? -sum : sum) * (0.5 * kInvPi);
    return std::max(f, 0.0);
}

namespace {

Vec3 unitNewell(std::span<const Vec3> poly) {
    return unitOrZero(newellNormal(poly));
}

// ---------------------------------------------------------------------------
// Quadrature rules and cells for the adaptive area-to-area integration.

/// A convex cell of the receiver: a triangle (k = 3) or a bilinear quad (k = 4).
struct Cell {
    std::array<Vec3, 4> v;
    int k = 3;
    std::span<const Vec3> span() const { return {v.data(), std::size_t(k)}; }
};

inline Vec3 bilinear(const std::array<Vec3, 4>& v, double s, double t) {
    return (1 - s) * (1 - t) * v[0] + s * (1 - t) * v[1] + s * t * v[2] + (1 - s) * t * v[3];
}

/// Tensor Gauss-Legendre over the bilinear map of a quad, calling f(x, w).
template <class F>
void forQuadPoints(const std::array<Vec3, 4>& v, const GaussRule1d& g, int n, F&& f) {
    for (int j = 0; j < n; ++j) {
        const double t = g.x[j];
        for (int i = 0; i < n; ++i) {
            const double s = g.x[i];
            const Vec3 ds = (1 - t) * (v[1] - v[0]) + t * (v[2] - v[3]);
            const Vec3 dt = (1 - s) * (v[3] - v[0]) + s * (v[2] - v[1]);
            const double jac = glm::length(glm::cross(ds, dt));
            f(bilinear(v, s, t), g.w[i] * g.w[j] * jac);
        }
    }
}

/// Collapsed (Duffy) rule on triangle (a, b, c): x = a + s (b - a) + s t (c - b),
/// Jacobian 2 A s, so the tensor Gauss rule in (s, t) integrates polynomials
/// of degree 2n - 2 exactly and the weights sum to the area.
template <class F>
void forTrianglePoints(Vec3 a, Vec3 b, Vec3 c, const GaussRule1d& g, int n, F&& f) {
    const double twoArea = glm::length(glm::cross(b - a, c - a));
    for (int i = 0; i < n; ++i) {
        const double s = g.x[i];
        for (int j = 0; j < n; ++j) {
            const double t = g.x[j];
            f(a + s * (b - a) + s * t * (c - b), g.w[i] * g.w[j] * twoArea * s);
        }
    }
}

template <class F>
void forCellPoints(const Cell& c, const GaussRule1d& g, int n, F&& f) {
    if (c.k == 4)
        forQuadPoints(c.v, g, n, f);
    else
        forTrianglePoints(c.v[0], c.v[1], c.v[2], g, n, f);
}

/// Fan of a polygon with more than four vertices about its centroid: for the
/// nearly regular polygons that reach this path (disks, hexagons) the pieces
/// are well shaped, unlike a fan from one vertex.
std::vector<Cell> fanCells(std::span<const Vec3> poly) {
    std::vector<Cell> cells;
    const std::size_t k = poly.size();
    if (k == 3 || k == 4) {
        Cell c;
        c.k = int(k);
        for (std::size_t i = 0; i < k; ++i) c.v[i] = poly[i];
        cells.push_back(c);
        return cells;
    }
    const Vec3 o = polygonCentroid(poly);
    for (std::size_t i = 0; i < k; ++i) {
        Cell c;
        c.k = 3;
        c.v[0] = o;
        c.v[1] = poly[i];
        c.v[2] = poly[(i + 1) % k];
        cells.push_back(c);
    }
    return cells;
}

/// Children of a cell for the adaptive integration. Triangles: midpoint
/// split into 4. Quads: bilinear quarters, or halves across the long side
/// when the cell is elongated, since Gauss rules on elongated cells next to
/// a singular edge converge far more slowly than on square ones (a 1 x 2
/// receiver sharing its short edge loses three digits at equal depth).
/// `halvings` is the number of times each child's extent was halved (1 for
/// halves, 2 for quarters), so depth limits mean the same for both.
struct Split {
    std::array<Cell, 4> kids;
    int count = 4;
    int halvings = 2;
};

Split splitCell(const Cell& c) {
    Split s;
    auto& out = s.kids;
    if (c.k == 4) {
        const auto& v = c.v;
        const Vec3 m01 = 0.5 * (v[0] + v[1]), m12 = 0.5 * (v[1] + v[2]);
        const Vec3 m23 = 0.5 * (v[2] + v[3]), m30 = 0.5 * (v[3] + v[0]);
        const double lu = glm::length(v[1] - v[0]) + glm::length(v[2] - v[3]);
        const double lv = glm::length(v[3] - v[0]) + glm::length(v[2] - v[1]);
        for (Cell& o : out) o.k = 4;
        if (lu > 1.5 * lv) {
            out[0].v = {v[0], m01, m23, v[3]};
            out[1].v = {m01, v[1], v[2], m23};
            s.count = 2;
            s.halvings = 1;
        } else if (lv > 1.5 * lu) {
            out[0].v = {v[0], v[1], m12, m30};
            out[1].v = {m30, m12, v[2], v[3]};
            s.count = 2;
            s.halvings = 1;
        } else {
            const Vec3 mc = 0.25 * (v[0] + v[1] + v[2] + v[3]);
            out[0].v = {v[0], m01, mc, m30};
            out[1].v = {m01, v[1], m12, mc};
            out[2].v = {mc, m12, v[2], m23};
            out[3].v = {m30, mc, m23, v[3]};
        }
    } else {
        const Vec3 a = c.v[0], b = c.v[1], cc = c.v[2];
        const Vec3 mab = 0.5 * (a + b), mbc = 0.5 * (b + cc), mca = 0.5 * (cc + a);
        out[0].v = {a, mab, mca, Vec3(0.0)};
        out[1].v = {mab, b, mbc, Vec3(0.0)};
        out[2].v = {mca, mbc, cc, Vec3(0.0)};
        out[3].v = {mbc, mca, mab, Vec3(0.0)};
        for (Cell& o : out) o.k = 3;
    }
    return s;
}

/// Distance from a point to a convex planar polygon with unit normal sn.
double pointPolygonDistance(Vec3 x, std::span<const Vec3> poly, Vec3 sn) {
    const std::size_t k = poly.size();
    const double h = glm::dot(x - poly[0], sn);
    const Vec3 q = x - h * sn;
    bool inside = true;
    double best = kInf;
    for (std::size_t i = 0; i < k; ++i) {
        const Vec3 a = poly[i], b = poly[(i + 1) % k];
        const Vec3 e = b - a;
        if (glm::dot(glm::cross(e, q - a), sn) < 0.0) inside = false;
        best = std::min(best, segmentDistance(x, a, b));
    }
    return inside ? std::abs(h) : best;
}

struct Source {
    std::span<const Vec3> poly;
    Vec3 normal;
};

struct Integrator {
    Source src;
    Vec3 n;  ///< receiver normal
    const GaussRule1d& g;
    int order;
    int maxDepth;
    double farRatio;  ///< distance / cell radius beyond which one rule suffices
    double tolPerSqrtArea = 0.0;

    double rule(const Cell& c) const {
        double s = 0.0;
        forCellPoints(c, g, order, [&](Vec3 x, double w) {
            s += w * pointPolygonFormFactor(x, n, src.poly, src.normal, false);
        });
        return s;
    }

    /// Smooth enough for the base rule: the kernel's nearest singularity (the
    /// source itself) is far compared with the cell, and the cell does not
    /// straddle the source's plane (where the one-sided kernel has a kink).
    bool isFar(const Cell& c) const {
        Vec3 centre(0.0);
        for (int i = 0; i < c.k; ++i) centre += c.v[i];
        centre /= double(c.k);
        double radius = 0.0;
        double hlo = kInf, hhi = -kInf;
        for (int i = 0; i < c.k; ++i) {
            radius = std::max(radius, glm::length(c.v[i] - centre));
            const double h = glm::dot(c.v[i] - src.poly[0], src.normal);
            hlo = std::min(hlo, h);
            hhi = std::max(hhi, h);
        }
        if (hlo < 0.0 && hhi > 0.0) return false;
        return pointPolygonDistance(centre, src.poly, src.normal) > farRatio * radius;
    }

    /// Integral over `c` given its base-rule estimate; splits while the two
    /// levels disagree by more than the cell's share of the tolerance.
    /// `halvings` counts how often the cell's extent has been halved.
    double refine(const Cell& c, double estimate, double area, int halvings) const {
        if (halvings >= 2 * maxDepth || isFar(c)) return estimate;
        const Split split = splitCell(c);
        std::array<double, 4> ki{};
        double sum = 0.0;
        for (int i = 0; i < split.count; ++i) sum += ki[i] = rule(split.kids[i]);
        // Tolerance proportional to sqrt(area): along a singular edge the
        // cells' shares then add up to the global tolerance at every depth.
        if (std::abs(sum - estimate) <= tolPerSqrtArea * std::sqrt(area)) return sum;
        double total = 0.0;
        const double kidArea = area / split.count;
        for (int i = 0; i < split.count; ++i)
            total += refine(split.kids[i], ki[i], kidArea, halvings + split.halvings);
        return total;
    }
};

}  // namespace

double pointPolygonFormFactor(Vec3 p, Vec3 n, std::span<const Vec3> poly, bool twoSided) {
    if (poly.size() < 3) return 0.0;
    return pointPolygonFormFactor(p, unitOrZero(n), poly, unitNewell(poly), twoSided);
}

QuadratureRule polygonQuadrature(std::span<const Vec3> poly, int order) {
    const GaussRule1d& g = gaussRule(order);
    QuadratureRule rule;
    if (poly.size() < 3) return rule;
    auto add = [&](Vec3 x, double w) {
        rule.points.push_back(x);
        rule.weights.push_back(w);
    };
    for (const Cell& c : fanCells(poly)) forCellPoints(c, g, order, add);
    return rule;
}

double polygonFormFactor(std::span<const Vec3> receiver, Vec3 receiverNormal,
                         std::span<const Vec3> source, int order, double relTol, int maxDepth) {
    if (receiver.size() < 3 || source.size() < 3) return 0.0;
    const Vec3 n = unitOrZero(receiverNormal);
    const Vec3 sn = unitNewell(source);
    const double areaR = polygonArea(receiver);
    if (!(areaR > 0.0)) return 0.0;

    // Culls: the source entirely below the receiver's horizon, or the
    // receiver entirely behind the one-sided source.
    double shi = -kInf, rhi = -kInf;
    for (const Vec3& v : source) shi = std::max(shi, glm::dot(v - receiver[0], n));
    for (const Vec3& v : receiver) rhi = std::max(rhi, glm::dot(v - source[0], sn));
    if (shi <= 0.0 || rhi <= 0.0) return 0.0;

    // Gauss-Legendre with n points converges like rho^(-2n), rho the
    // Bernstein-ellipse parameter of the nearest singularity (Trefethen 2008);
    // with the singularity at a distance a * radius, rho = a + sqrt(a^2 - 1).
    const double tol = std::max(relTol, 1e-15);
    const double rho = std::pow(tol, -1.0 / (2.0 * order));
    const double farRatio = 0.5 * (rho + 1.0 / rho);

    Integrator in{{source, sn}, n, gaussRule(order), order, std::max(maxDepth, 0), farRatio};
    const std::vector<Cell> cells = fanCells(receiver);
    std::vector<double> est(cells.size()), area(cells.size());
    double total0 = 0.0;
    for (std::size_t i = 0; i < cells.size(); ++i) {
        est[i] = in.rule(cells[i]);
        area[i] = polygonArea(cells[i].span());
        total0 += est[i];
    }
    in.tolPerSqrtArea = tol * std::abs(total0) / std::sqrt(areaR);
    double total = 0.0;
    for (std::size_t i = 0; i < cells.size(); ++i) total += in.refine(cells[i], est[i], area[i], 0);
    return total / areaR;
}

namespace {

/// `rays` stratified, jittered shadow rays between the two polygons into
/// `queries`, their results into `blocked`. The k-th receiver stratum is
/// paired with a random source stratum (a random permutation), so both ends
/// stay stratified but pairs are decorrelated.
void castStratifiedRays(const Visibility& vis, std::span<const Vec3> receiver, int receiverPatch,
                        std::span<const Vec3> source, int sourcePatch, int rays, std::uint64_t seed,
                        std::vector<SegmentQuery>& queries, std::vector<std::uint8_t>& blocked) {
    HRAD_ASSERT(rays > 0, "visibleFraction needs at least one ray");
    Rng rng(seed);
    const PolygonSampler rs(receiver), ss(source);
    thread_local std::vector<Vec3> pr, ps;
    thread_local std::vector<int> perm;
    stratifiedPoints(rs, rays, rng, pr);
    stratifiedPoints(ss, rays, rng, ps);
    perm.resize(rays);
    std::iota(perm.begin(), perm.end(), 0);
    for (int i = rays - 1; i > 0; --i) {
        const int j = std::min(int(rng.uniform() * (i + 1)), i);
        std::swap(perm[i], perm[j]);
    }
    queries.resize(rays);
    for (int i = 0; i < rays; ++i)
        queries[i] = SegmentQuery{pr[i], ps[perm[i]], receiverPatch, sourcePatch};
    blocked.assign(rays, 0);
    vis.occluded(queries, blocked);
}

}  // namespace

double visibleFraction(const Visibility& vis, std::span<const Vec3> receiver, int receiverPatch,
                       std::span<const Vec3> source, int sourcePatch, int rays,
                       std::uint64_t seed) {
    thread_local std::vector<SegmentQuery> queries;
    thread_local std::vector<std::uint8_t> blocked;
    castStratifiedRays(vis, receiver, receiverPatch, source, sourcePatch, rays, seed, queries,
                       blocked);
    int open = 0;
    for (int i = 0; i < rays; ++i) open += blocked[i] ? 0 : 1;
    return double(open) / double(rays);
}

double weightedVisibleFraction(const Visibility& vis, std::span<const Vec3> receiver,
                               Vec3 receiverNormal, int receiverPatch, std::span<const Vec3> source,
                               Vec3 sourceNormal, int sourcePatch, int rays, std::uint64_t seed) {
    thread_local std::vector<SegmentQuery> queries;
    thread_local std::vector<std::uint8_t> blocked;
    castStratifiedRays(vis, receiver, receiverPatch, source, sourcePatch, rays, seed, queries,
                       blocked);
    return kernelWeightedVisibleFraction(queries, blocked, receiverNormal, sourceNormal);
}

Estimate monteCarloFormFactor(std::span<const Vec3> receiver, Vec3 receiverNormal,
                              std::span<const Vec3> source, Vec3 sourceNormal, int samples,
                              std::uint64_t seed, const Visibility* vis, int receiverPatch,
                              int sourcePatch) {
    HRAD_ASSERT(samples > 1, "monteCarloFormFactor needs at least two samples");
    const Vec3 nr = unitOrZero(receiverNormal), ns = unitOrZero(sourceNormal);
    const PolygonSampler rs(receiver), ss(source);
    const double areaS = ss.area();
    Rng rng(seed);

    // F_rs = 1/A_r int_r int_s cos_r cos_s V / (pi r^2): with x uniform on r
    // and y uniform on s, the estimator is A_s * kernel (Cohen and Wallace
    // 1993, sec. 4.9).
    constexpr int kChunk = 256;
    std::array<double, kChunk> value{};
    std::array<SegmentQuery, kChunk> queries;
    std::array<int, kChunk> slot{};
    std::array<std::uint8_t, kChunk> blocked{};
    double sum = 0.0, sum2 = 0.0;
    for (int start = 0; start < samples; start += kChunk) {
        const int m = std::min(kChunk, samples - start);
        int nq = 0;
        for (int i = 0; i < m; ++i) {
            const double u1 = rng.uniform(), u2 = rng.uniform();
            const double u3 = rng.uniform(), u4 = rng.uniform();
            const Vec3 x = rs.sample(u1, u2), y = ss.sample(u3, u4);
            const Vec3 d = y - x;
            const double r2 = glm::dot(d, d);
            const double cr = glm::dot(nr, d), cs = -glm::dot(ns, d);
            value[i] = (cr > 0.0 && cs > 0.0 && r2 > 0.0) ? areaS * cr * cs / (kPi * r2 * r2) : 0.0;
            if (vis && value[i] > 0.0) {
                queries[nq] = SegmentQuery{x, y, receiverPatch, sourcePatch};
                slot[nq++] = i;
            }
        }
        if (vis && nq > 0) {
            vis->occluded(std::span<const SegmentQuery>(queries.data(), std::size_t(nq)),
                          std::span<std::uint8_t>(blocked.data(), std::size_t(nq)));
            for (int q = 0; q < nq; ++q)
                if (blocked[q]) value[slot[q]] = 0.0;
        }
        for (int i = 0; i < m; ++i) {
            sum += value[i];
            sum2 += value[i] * value[i];
        }
    }
    Estimate e;
    const double nS = double(samples);
    e.value = sum / nS;
    const double var = std::max(0.0, (sum2 - nS * e.value * e.value) / (nS - 1.0));
    e.standardError = std::sqrt(var / nS);
    return e;
}

}  // namespace hrad
