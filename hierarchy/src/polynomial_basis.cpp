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

/// The reference functions of the shape at `st` (basisSize(k) values).
void reference(std::size_t corners, int k, Vec2 st, double* out) {
    const int n = basisSize(k);
    std::fill(out, out + n, 0.0);
    if (corners == 4) {
        double ps[4], pt[4];
        legendre(k, st.x, ps);
        legendre(k, st.y, pt);
        for (int b = 0; b <= k; ++b)
            for (int a = 0; a <= k; ++a)
                out[a + (k + 1) * b] = std::sqrt((2.0 * a + 1.0) * (2.0 * b + 1.0)) * ps[a] * pt[b];
    } else if (corners == 3) {
        const TriangleReference& r = triangleReference(k);
        double m[kMaxBasisSize];
        for (int j = 0; j < r.n; ++j) m[j] = std::pow(st.x, r.a[j]) * std::pow(st.y, r.b[j]);
        for (int i = 0; i < r.n; ++i) {
            double s = 0.0;
            for (int j = 0; j <= i; ++j) s += r.C[i * r.n + j] * m[j];
            out[i] = s;
        }
    } else {
        out[0] = 1.0;
    }
}

/// The mean of the corners (the point a polygon's one-point rule takes).
Vec2 cornerMean(std::span<const Vec2> p) {
    Vec2 c(0.0);
    for (const Vec2& x : p) c += x;
    return c / double(p.size());
}

}  // namespace

Vec2 paramToPoint(std::span<const Vec2> p, Vec2 st) {
    if (p.size() == 4) {
        const double s = st.x, t = st.y;
        return 0.25 * ((1 - s) * (1 - t) * p[0] + (1 + s) * (1 - t) * p[1] +
                       (1 + s) * (1 + t) * p[2] + (1 - s) * (1 + t) * p[3]);
    }
    if (p.size() == 3) return p[0] + st.x * (p[1] - p[0]) + st.y * (p[2] - p[0]);
    return cornerMean(p);
}

Vec2 pointToParam(std::span<const Vec2> p, Vec2 x) {
    if (p.size() == 3) {
        const Vec2 u = p[1] - p[0], v = p[2] - p[0], d = x - p[0];
        const double det = u.x * v.y - u.y * v.x;
        return {(d.x * v.y - d.y * v.x) / det, (u.x * d.y - u.y * d.x) / det};
    }
    if (p.size() != 4) return Vec2(0.0);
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

void elementRule(std::span<const Vec2> p, int m, ElementRule& out) {
    out.params.clear();
    out.points.clear();
    out.weights.clear();
    if (p.size() != 3 && p.size() != 4) {
        out.params.push_back(Vec2(0.0));
        out.points.push_back(cornerMean(p));
        out.weights.push_back(1.0);
        return;
    }
    HRAD_ASSERT(m >= 1 && m <= 8, "Gauss-Legendre rule of {} points", m);
    double x[8], w[8];
    gaussLegendre(m, x, w);
    double sum = 0.0;
    for (int j = 0; j < m; ++j)
        for (int i = 0; i < m; ++i) {
            Vec2 st;
            double wt;
            if (p.size() == 4) {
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
            out.points.push_back(paramToPoint(p, st));
            out.weights.push_back(wt);
            sum += wt;
        }
    for (double& v : out.weights) v /= sum;
}

void orthonormalize(std::span<const Vec2> p, int k, double* G) {
    const int n = basisSize(k);
    std::fill(G, G + n * n, 0.0);
    if (p.size() == 3) {
        for (int i = 0; i < triangleSize(k); ++i) G[i * n + i] = 1.0;
        return;
    }
    if (p.size() != 4) {
        G[0] = 1.0;
        return;
    }
    ElementRule r;
    elementRule(p, k + 2, r);
    std::array<double, kMaxBasisSize * kMaxBasisSize> M{};
    double psi[kMaxBasisSize];
    for (std::size_t a = 0; a < r.weights.size(); ++a) {
        reference(4, k, r.params[a], psi);
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j) M[i * n + j] += r.weights[a] * psi[i] * psi[j];
    }
    inverseCholesky(n, M.data(), G);
}

void evaluateBasis(std::span<const Vec2> p, int k, const double* G, Vec2 st, double* out) {
    const int n = basisSize(k);
    double psi[kMaxBasisSize];
    reference(p.size(), k, st, psi);
    for (int i = 0; i < n; ++i) {
        double s = 0.0;
        for (int j = 0; j <= i; ++j) s += G[i * n + j] * psi[j];
        out[i] = s;
    }
}

void twoScale(std::span<const Vec2> child, const double* Gc, std::span<const Vec2> parent,
              const double* Gp, int k, double* T) {
    const int n = basisSize(k);
    std::fill(T, T + n * n, 0.0);
    ElementRule r;
    elementRule(child, k + 2, r);
    double fc[kMaxBasisSize], fp[kMaxBasisSize];
    for (std::size_t a = 0; a < r.weights.size(); ++a) {
        evaluateBasis(child, k, Gc, r.params[a], fc);
        evaluateBasis(parent, k, Gp, pointToParam(parent, r.points[a]), fp);
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j) T[i * n + j] += r.weights[a] * fc[i] * fp[j];
    }
}

}  // namespace hrad::hierarchy
