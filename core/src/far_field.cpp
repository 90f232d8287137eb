// The far-field form of Lambert's factor and its bound (far_field.h).
#include <hrad/core/far_field.h>

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace hrad {

namespace {
/// C_k = (k+1)(k+2)(k+3)/6, the Gegenbauer coefficients' bound at x = 1.
constexpr double gegenbauer(int k) {
    return double((k + 1) * (k + 2) * (k + 3)) / 6.0;
}
/// C_(k+1) / C_k = (k+4)/(k+1) <= 5/2 for k >= 1: the tails from K >= 1
/// are at most C_K sigma^K / (1 - 5/2 sigma).
constexpr double kRatio = 2.5;
/// Beyond this sigma = rho / r the form is not used.
constexpr double kMaxSigma = 0.35;
/// m2 = M_2 / (A rho^2) is 1/8 on the thinnest right triangle, 1/6 on an
/// isosceles sliver and 1/3 on a square: farFieldMayApply assumes at least
/// this, and a polygon below it (none that is convex, by these cases) has
/// no far field.
constexpr double kMinM2 = 0.1;
}  // namespace

double farFieldTailBound(int order, double sigma, double q, double m2) {
    if (!(kRatio * sigma < 1.0) || order < 2) return kInf;
    double power = 1.0;
    for (int k = 0; k < order; ++k) power *= sigma;
    return m2 * power * (gegenbauer(order) + q * gegenbauer(order - 1)) / (1.0 - kRatio * sigma);
}

FarFieldEvaluator::FarFieldEvaluator(const FarFieldSource& s, Vec3 n, double relTol)
    : s_(&s), n_(n), tol_(relTol) {
    if (!s.valid || !(relTol > 0.0)) return;
    const double c = glm::dot(n, s.normal);
    tau_ = std::sqrt(std::max(0.0, 1.0 - c * c));
    // The bound is at least m2 C_4 sigma^4 (its first term, the smaller of
    // the two orders' for sigma < 0.57): nearer than sigmaMax, no far field.
    const double sigmaMax =
        std::min(kMaxSigma, std::sqrt(std::sqrt(relTol / (s.m2 * gegenbauer(4)))));
    r2Min_ = s.radius * s.radius / (sigmaMax * sigmaMax);
    on_ = true;
}

bool FarFieldEvaluator::evaluate(Vec3 p, double& F, double* bound) const {
    if (!on_) return false;
    const FarFieldSource& s = *s_;
    const Vec3 u = s.centroid - p;
    const double h = -glm::dot(s.normal, u);
    if (!(h > 0.0)) return false;  // on or behind the source's plane
    const double r2 = glm::dot(u, u);
    if (!(r2 > r2Min_)) return false;  // too near for the tolerance
    // |n . (y - c)| <= tau rho for every y of the source: all of it in
    // front of x's tangent plane, with a margin against rounding.
    const double nu = glm::dot(n_, u);
    if (!(nu > tau_ * s.radius * (1.0 + 1e-9) + 1e-300)) return false;
    // B = T_K / (1 - T_2) with T_K = m2 sigma^K (C_K + q C_(K-1)) / D,
    // D = 1 - 5/2 sigma, q = tau / cos = tau r / nu; times nu D:
    //   B = m2 sigma^K (C_K nu + C_(K-1) tau r) / (D nu - m2 sigma^2 (10 nu + 4 tau r)).
    const double r = std::sqrt(r2), sigma = s.radius / r, s2 = sigma * sigma;
    const double tr = tau_ * r;
    const double num = s.m2 * s2 * (s.order == 4 ? s2 * (35.0 * nu + 20.0 * tr)
                                                 : sigma * (20.0 * nu + 10.0 * tr));
    const double den = (1.0 - kRatio * sigma) * nu - s.m2 * s2 * (10.0 * nu + 4.0 * tr);
    if (!(den > 0.0) || !(num <= tol_ * den)) return false;
    if (bound) *bound = num / den;
    // F = (h / pi) [A f(u) + tr(H J) / 2], f(u) = (n . u) / r^4 and
    // tr(H J) / 2 = r^-6 [-4 u.J.n - 2 (n . u) tr J + 12 (n . u) u.J.u / r^2].
    const Vec3 Ju{s.J[0] * u.x + s.J[3] * u.y + s.J[4] * u.z,
                  s.J[3] * u.x + s.J[1] * u.y + s.J[5] * u.z,
                  s.J[4] * u.x + s.J[5] * u.y + s.J[2] * u.z};
    const double inv2 = 1.0 / r2, inv4 = inv2 * inv2;
    const double trJ = s.J[0] + s.J[1] + s.J[2];
    const double uJn = glm::dot(Ju, n_), uJu = glm::dot(Ju, u);
    const double correction =
        inv4 * inv2 * (-4.0 * uJn - 2.0 * nu * trJ + 12.0 * nu * uJu * inv2);
    F = std::max(0.0, h * kInvPi * (s.area * nu * inv4 + correction));
    return true;
}

FarFieldSource::FarFieldSource(std::span<const Vec3> poly, Vec3 unitNormal) : normal(unitNormal) {
    const std::size_t k = poly.size();
    if (k < 3) return;
    // Area and centroid from a fan about the first vertex.
    Vec3 c(0.0);
    double a = 0.0;
    for (std::size_t i = 1; i + 1 < k; ++i) {
        const double ai = 0.5 * glm::dot(glm::cross(poly[i] - poly[0], poly[i + 1] - poly[0]),
                                         unitNormal);
        a += ai;
        c += ai * (poly[0] + poly[i] + poly[i + 1]) / 3.0;
    }
    if (!(a > 0.0)) return;
    c /= a;
    // Second moments about c from the fan of triangles (c, v_i, v_i+1):
    // int_T d d^T dA = A_T / 12 (sum_j d_j d_j^T + s s^T), s = sum_j d_j,
    // with d = 0 at c.
    double m[6] = {0, 0, 0, 0, 0, 0};
    double rho2 = 0.0;
    for (std::size_t i = 0; i < k; ++i) {
        const Vec3 d1 = poly[i] - c, d2 = poly[(i + 1) % k] - c, sum = d1 + d2;
        rho2 = std::max(rho2, glm::dot(d1, d1));
        const double at = 0.5 * glm::dot(glm::cross(d1, d2), unitNormal) / 12.0;
        const Vec3 ds[3] = {d1, d2, sum};
        for (const Vec3& d : ds) {
            m[0] += at * d.x * d.x;
            m[1] += at * d.y * d.y;
            m[2] += at * d.z * d.z;
            m[3] += at * d.x * d.y;
            m[4] += at * d.x * d.z;
            m[5] += at * d.y * d.z;
        }
    }
    const double trJ = m[0] + m[1] + m[2];
    if (!(rho2 > 0.0) || !(trJ > 0.0)) return;
    // Centrally symmetric within rounding of its size: v_i + v_i+k/2 the
    // same point for every i. The odd moments then vanish to rounding,
    // far below any tolerance this form is asked for.
    bool symmetric = k % 2 == 0;
    for (std::size_t i = 0; symmetric && i < k / 2; ++i) {
        const Vec3 e = poly[i] + poly[i + k / 2] - poly[0] - poly[k / 2];
        symmetric = glm::dot(e, e) <= 1e-24 * rho2;
    }
    centroid = c;
    area = a;
    radius = std::sqrt(rho2);
    m2 = std::min(1.0, trJ / (a * rho2));
    // farFieldMayApply's assumption: a polygon below it takes no far field,
    // so that the test never refuses a point the form would take.
    if (m2 < kMinM2) return;
    for (int i = 0; i < 6; ++i) J[i] = m[i];
    order = symmetric ? 4 : 3;
    valid = true;
}

// rho >= R / 2 and r <= |p - m| + rho, so sigma >= (R/2) / (|p - m| + R/2);
// the bound is at least m2 C_4 sigma^4 with m2 >= kMinM2.
bool farFieldMayApply(std::span<const Vec3> poly, const Vec3* p, std::size_t count,
                      double relTol) {
    if (!(relTol > 0.0) || poly.size() < 3 || count == 0) return false;
    Vec3 m(0.0);
    for (const Vec3& v : poly) m += v;
    m /= double(poly.size());
    double R2 = 0.0;
    for (const Vec3& v : poly) R2 = std::max(R2, glm::dot(v - m, v - m));
    const double dMin = farFieldMinDistance(std::sqrt(R2), relTol);
    for (std::size_t i = 0; i < count; ++i)
        if (glm::dot(p[i] - m, p[i] - m) >= dMin * dMin) return true;
    return false;
}

FarFieldEstimate farFieldEstimate(const FarFieldSource& s, Vec3 p, Vec3 n) {
    FarFieldEstimate e;
    const FarFieldEvaluator ev(s, n, kInf);
    e.applicable = ev(p, e.value, &e.bound);
    if (!e.applicable) e.bound = kInf;
    return e;
}

bool farFieldFormFactor(const FarFieldSource& s, Vec3 p, Vec3 n, double relTol, double& F,
                        double* bound) {
    return FarFieldEvaluator(s, n, relTol)(p, F, bound);
}

double farFieldMinDistance(double radius, double relTol) {
    const double sigmaMax = std::sqrt(std::sqrt(relTol / (kMinM2 * gegenbauer(4))));
    return sigmaMax < 1.0 ? 0.5 * radius * (1.0 / sigmaMax - 1.0) : 0.0;
}

std::size_t formFactorsWithFarField(const LambertSource& s, const FarFieldSource& far,
                                    double relTol, const Vec3* p, std::size_t count, Vec3 n,
                                    double* out, double* maxBound) {
    if (!(relTol > 0.0) || !far.valid) {
        lambertFormFactors(s, p, count, n, out);
        return 0;
    }
    // The points the far field does not take, through the SIMD kernel in
    // chunks (its values do not depend on the batch).
    constexpr std::size_t kChunk = 64;
    Vec3 near[kChunk];
    std::uint32_t at[kChunk];
    double f[kChunk];
    std::size_t m = 0, taken = 0;
    auto flush = [&] {
        lambertFormFactors(s, near, m, n, f);
        for (std::size_t j = 0; j < m; ++j) out[at[j]] = f[j];
        m = 0;
    };
    const FarFieldEvaluator ev(far, n, relTol);
    for (std::size_t i = 0; i < count; ++i) {
        double b = 0.0;
        if (ev(p[i], out[i], maxBound ? &b : nullptr)) {
            ++taken;
            if (maxBound) *maxBound = std::max(*maxBound, b);
            continue;
        }
        near[m] = p[i];
        at[m++] = std::uint32_t(i);
        if (m == kChunk) flush();
    }
    if (m > 0) flush();
    return taken;
}

}  // namespace hrad
