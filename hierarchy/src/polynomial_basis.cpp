#include <hrad/core/error.h>
#include <hrad/core/form_factor.h>
#include <hrad/hierarchy/polynomial_basis.h>

#include <algorithm>
#include <array>
#include <cmath>

namespace hrad::hierarchy {

std::string_view toString(ElementBasis b) {
    switch (b) {
        case ElementBasis::Constant:
            return "constant";
        case ElementBasis::Linear:
            return "linear";
        case ElementBasis::Quadratic:
            return "quadratic";
        case ElementBasis::Cubic:
            return "cubic";
    }
    return "constant";
}

ElementBasis parseElementBasis(std::string_view name) {
    for (ElementBasis b : {ElementBasis::Constant, ElementBasis::Linear, ElementBasis::Quadratic,
                           ElementBasis::Cubic})
        if (name == toString(b)) return b;
    throw Error(fmt::format("unknown basis '{}' (constant, linear, quadratic, cubic)", name));
}

namespace {

int triangleSize(int k) {
    return (k + 1) * (k + 2) / 2;
}

/// Legendre P_0..P_k at x.
void legendre(int k, double x, double* p) {
    p[0] = 1.0;
    if (k >= 1) p[1] = x;
    for (int n = 2; n <= k; ++n) p[n] = ((2.0 * n - 1.0) * x * p[n - 1] - (n - 1.0) * p[n - 2]) / n;
}

/// Lower-triangular L^-1 of the Cholesky factor of SPD `M` (n x n), in place
/// into G.
void inverseCholesky(int n, const double* M, double* G) {
    std::array<double, kMaxBasisSize * kMaxBasisSize> L{};
    for (int i = 0; i < n; ++i)
        for (int j = 0; j <= i; ++j) {
            double s = M[i * n + j];
            for (int k = 0; k < j; ++k) s -= L[i * n + k] * L[j * n + k];
            if (i == j) {
                HRAD_ASSERT(s > 0.0, "basis Gram matrix not positive definite ({})", s);
                L[i * n + i] = std::sqrt(s);
            } else {
                L[i * n + j] = s / L[j * n + j];
            }
        }
    std::fill(G, G + n * n, 0.0);
    for (int i = 0; i < n; ++i) {
        G[i * n + i] = 1.0 / L[i * n + i];
        for (int j = 0; j < i; ++j) {
            double s = 0.0;
            for (int k = j; k < i; ++k) s += L[i * n + k] * G[k * n + j];
            G[i * n + j] = -s / L[i * n + i];
        }
    }
}

/// The reference triangle's orthonormal basis of P_k over the graded
/// monomials s^a t^b: psi_i = sum_j C[i][j] m_j (Gram-Schmidt by the exact
/// moments int s^a t^b = a! b! / (a + b + 2)!, over the area 1/2).
struct TriangleReference {
    int n = 0;
    std::array<int, kMaxBasisSize> a{}, b{};
    std::array<double, kMaxBasisSize * kMaxBasisSize> C{};
    explicit TriangleReference(int k) {
        for (int d = 0; d <= k; ++d)
            for (int j = 0; j <= d; ++j, ++n) {
                a[n] = d - j;
                b[n] = j;
            }
        auto fact = [](int x) {
            double f = 1.0;
            for (int i = 2; i <= x; ++i) f *= i;
            return f;
        };
        std::array<double, kMaxBasisSize * kMaxBasisSize> M{};
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j) {
                const int p = a[i] + a[j], q = b[i] + b[j];
                M[i * n + j] = 2.0 * fact(p) * fact(q) / fact(p + q + 2);
            }
        inverseCholesky(n, M.data(), C.data());
    }
};

const TriangleReference& triangleReference(int k) {
    static const std::array<TriangleReference, 4> refs{TriangleReference(0), TriangleReference(1),
                                                       TriangleReference(2), TriangleReference(3)};
    return refs[std::size_t(k)];
}

/// The graded monomials s^a t^b of total degree <= k (triangleSize(k)).
void monomials(int k, Vec2 st, double* m) {
    // Powers by products, not std::pow (the basis is evaluated per Gauss
    // point of every link).
    double ps[4] = {1.0, st.x, st.x * st.x, st.x * st.x * st.x};
    double pt[4] = {1.0, st.y, st.y * st.y, st.y * st.y * st.y};
    HRAD_ASSERT(k <= 3, "monomials of degree {}", k);
    int n = 0;
    for (int d = 0; d <= k; ++d)
        for (int j = 0; j <= d; ++j, ++n) m[n] = ps[d - j] * pt[j];
}

/// The reference functions of the shape at `st` (basisSize(k) values).
void reference(BasisShape shape, int k, Vec2 st, double* out) {
    const int n = basisSize(k);
    std::fill(out, out + n, 0.0);
    if (shape == BasisShape::Tensor) {
        double ps[4], pt[4];
        legendre(k, st.x, ps);
        legendre(k, st.y, pt);
        // sqrt((2a + 1)(2b + 1)), the Legendre products' normalisation.
        static const std::array<double, 16> norm = [] {
            std::array<double, 16> v{};
            for (int b = 0; b < 4; ++b)
                for (int a = 0; a < 4; ++a)
                    v[std::size_t(a + 4 * b)] = std::sqrt((2.0 * a + 1.0) * (2.0 * b + 1.0));
            return v;
        }();
        for (int b = 0; b <= k; ++b)
            for (int a = 0; a <= k; ++a)
                out[a + (k + 1) * b] = norm[std::size_t(a + 4 * b)] * ps[a] * pt[b];
    } else if (shape == BasisShape::Triangle) {
        const TriangleReference& r = triangleReference(k);
        double m[kMaxBasisSize];
        monomials(k, st, m);
        for (int i = 0; i < r.n; ++i) {
            double s = 0.0;
            for (int j = 0; j <= i; ++j) s += r.C[i * r.n + j] * m[j];
            out[i] = s;
        }
    } else {
        monomials(k, st, out);
    }
}

/// A polygon's whitened frame: x = c + L st, c the area centroid, L the
/// lower Cholesky factor of the covariance of x over the polygon. Exact
/// moments of the fan triangles from corner 0 (a triangle's mean of x x^T is
/// (sum v v^T + S S^T) / 12, S the sum of its corners), about the corner mean
/// so that far-away patches keep their digits.
struct PolygonFrame {
    Vec2 c{0.0};
    double l11 = 1.0, l21 = 0.0, l22 = 1.0;
    explicit PolygonFrame(std::span<const Vec2> p) {
        Vec2 o(0.0);
        for (const Vec2& x : p) o += x;
        o /= double(p.size());
        double A = 0.0, sxx = 0.0, sxy = 0.0, syy = 0.0;
        Vec2 m(0.0);
        for (std::size_t i = 1; i + 1 < p.size(); ++i) {
            const Vec2 a = p[0] - o, b = p[i] - o, d = p[i + 1] - o;
            const double area = 0.5 * ((b.x - a.x) * (d.y - a.y) - (b.y - a.y) * (d.x - a.x));
            const Vec2 S = a + b + d;
            A += area;
            m += area * S / 3.0;
            sxx += area * (a.x * a.x + b.x * b.x + d.x * d.x + S.x * S.x) / 12.0;
            sxy += area * (a.x * a.y + b.x * b.y + d.x * d.y + S.x * S.y) / 12.0;
            syy += area * (a.y * a.y + b.y * b.y + d.y * d.y + S.y * S.y) / 12.0;
        }
        HRAD_ASSERT(A > 0.0, "basis on a polygon of area {}", A);
        m /= A;
        const double cxx = sxx / A - m.x * m.x, cxy = sxy / A - m.x * m.y,
                     cyy = syy / A - m.y * m.y;
        HRAD_ASSERT(cxx > 0.0, "polygon covariance {}", cxx);
        c = o + m;
        l11 = std::sqrt(cxx);
        l21 = cxy / l11;
        const double r = cyy - l21 * l21;
        HRAD_ASSERT(r > 0.0, "polygon covariance not positive definite ({})", r);
        l22 = std::sqrt(r);
    }
    Vec2 toPoint(Vec2 st) const { return c + Vec2(l11 * st.x, l21 * st.x + l22 * st.y); }
    Vec2 toParam(Vec2 x) const {
        const Vec2 d = x - c;
        const double s = d.x / l11;
        return {s, (d.y - l21 * s) / l22};
    }
};

}  // namespace

Vec2 paramToPoint(BasisShape shape, std::span<const Vec2> p, Vec2 st) {
    if (shape == BasisShape::Polygon) return PolygonFrame(p).toPoint(st);
    if (shape == BasisShape::Tensor) {
        const double s = st.x, t = st.y;
        return 0.25 * ((1 - s) * (1 - t) * p[0] + (1 + s) * (1 - t) * p[1] +
                       (1 + s) * (1 + t) * p[2] + (1 - s) * (1 + t) * p[3]);
    }
    return p[0] + st.x * (p[1] - p[0]) + st.y * (p[2] - p[0]);
}

Vec2 pointToParam(BasisShape shape, std::span<const Vec2> p, Vec2 x) {
    if (shape == BasisShape::Polygon) return PolygonFrame(p).toParam(x);
    if (shape == BasisShape::Triangle) {
        const Vec2 u = p[1] - p[0], v = p[2] - p[0], d = x - p[0];
        const double det = u.x * v.y - u.y * v.x;
        return {(d.x * v.y - d.y * v.x) / det, (u.x * d.y - u.y * d.x) / det};
    }
    Vec2 st(0.0);
    for (int it = 0; it < 20; ++it) {
        const double s = st.x, t = st.y;
        const Vec2 r = paramToPoint(p, st) - x;
        const Vec2 ds = 0.25 * ((1 - t) * (p[1] - p[0]) + (1 + t) * (p[2] - p[3]));
        const Vec2 dt = 0.25 * ((1 - s) * (p[3] - p[0]) + (1 + s) * (p[2] - p[1]));
        const double det = ds.x * dt.y - ds.y * dt.x;
        const Vec2 step{(r.x * dt.y - r.y * dt.x) / det, (ds.x * r.y - ds.y * r.x) / det};
        st -= step;
        if (std::abs(step.x) + std::abs(step.y) < 1e-15) break;
    }
    return st;
}

namespace {

/// m x m collapsed (Duffy) Gauss points on triangle (a, b, c), weights times
/// its area.
void triangleRule(Vec2 a, Vec2 b, Vec2 c, int m, const double* x, const double* w,
                  ElementRule& out) {
    const double area = 0.5 * std::abs((b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x));
    for (int j = 0; j < m; ++j)
        for (int i = 0; i < m; ++i) {
            const double u = 0.5 * (x[i] + 1.0), v = 0.5 * (x[j] + 1.0);
            out.points.push_back(a + u * (b - a) + (1.0 - u) * v * (c - a));
            out.weights.push_back(w[i] * w[j] * (1.0 - u) * area);
        }
}

}  // namespace

void elementRule(BasisShape shape, std::span<const Vec2> p, int m, ElementRule& out) {
    out.params.clear();
    out.points.clear();
    out.weights.clear();
    HRAD_ASSERT(m >= 1 && m <= 8, "Gauss-Legendre rule of {} points", m);
    double x[8], w[8];
    gaussLegendre(m, x, w);
    if (shape == BasisShape::Polygon) {
        for (std::size_t i = 1; i + 1 < p.size(); ++i)
            triangleRule(p[0], p[i], p[i + 1], m, x, w, out);
        const PolygonFrame frame(p);
        double sum = 0.0;
        for (const Vec2& y : out.points) out.params.push_back(frame.toParam(y));
        for (const double v : out.weights) sum += v;
        for (double& v : out.weights) v /= sum;
        return;
    }
    double sum = 0.0;
    for (int j = 0; j < m; ++j)
        for (int i = 0; i < m; ++i) {
            Vec2 st;
            double wt;
            if (shape == BasisShape::Tensor) {
                st = {x[i], x[j]};
                const double s = st.x, t = st.y;
                const Vec2 ds = 0.25 * ((1 - t) * (p[1] - p[0]) + (1 + t) * (p[2] - p[3]));
                const Vec2 dt = 0.25 * ((1 - s) * (p[3] - p[0]) + (1 + s) * (p[2] - p[1]));
                wt = w[i] * w[j] * std::abs(ds.x * dt.y - ds.y * dt.x);
            } else {
                const double u = 0.5 * (x[i] + 1.0), v = 0.5 * (x[j] + 1.0);
                st = {u, (1.0 - u) * v};
                wt = w[i] * w[j] * (1.0 - u);
            }
            out.params.push_back(st);
            out.points.push_back(paramToPoint(shape, p, st));
            out.weights.push_back(wt);
            sum += wt;
        }
    for (double& v : out.weights) v /= sum;
}

void orthonormalize(BasisShape shape, std::span<const Vec2> p, int k, double* G) {
    const int n = basisSize(k);
    std::fill(G, G + n * n, 0.0);
    if (shape == BasisShape::Triangle) {
        for (int i = 0; i < triangleSize(k); ++i) G[i * n + i] = 1.0;
        return;
    }
    // Gram matrix of the reference functions by a rule exact for degree 2k.
    const int used = shape == BasisShape::Tensor ? n : triangleSize(k);
    ElementRule r;
    elementRule(shape, p, k + 2, r);
    std::array<double, kMaxBasisSize * kMaxBasisSize> M{}, L{};
    double psi[kMaxBasisSize];
    for (std::size_t a = 0; a < r.weights.size(); ++a) {
        reference(shape, k, r.params[a], psi);
        for (int i = 0; i < used; ++i)
            for (int j = 0; j < used; ++j) M[i * used + j] += r.weights[a] * psi[i] * psi[j];
    }
    inverseCholesky(used, M.data(), L.data());
    for (int i = 0; i < used; ++i)
        for (int j = 0; j < used; ++j) G[i * n + j] = L[i * used + j];
}

void evaluateBasis(BasisShape shape, int k, const double* G, Vec2 st, double* out) {
    const int n = basisSize(k);
    double psi[kMaxBasisSize];
    reference(shape, k, st, psi);
    for (int i = 0; i < n; ++i) {
        double s = 0.0;
        for (int j = 0; j <= i; ++j) s += G[i * n + j] * psi[j];
        out[i] = s;
    }
}

void twoScale(BasisShape childShape, std::span<const Vec2> child, const double* Gc,
              BasisShape parentShape, std::span<const Vec2> parent, const double* Gp, int k,
              double* T) {
    const int n = basisSize(k);
    std::fill(T, T + n * n, 0.0);
    ElementRule r;
    elementRule(childShape, child, k + 2, r);
    double fc[kMaxBasisSize], fp[kMaxBasisSize];
    for (std::size_t a = 0; a < r.weights.size(); ++a) {
        evaluateBasis(childShape, k, Gc, r.params[a], fc);
        evaluateBasis(parentShape, k, Gp, pointToParam(parentShape, parent, r.points[a]), fp);
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j) T[i * n + j] += r.weights[a] * fc[i] * fp[j];
    }
}

}  // namespace hrad::hierarchy
