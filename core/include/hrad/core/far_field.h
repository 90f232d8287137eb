// The far-field form of Lambert's point-to-polygon factor, with a rigorous
// bound on its relative error: for a source far from the point compared
// with its size, the point-source factor at the source's centroid plus its
// second-order correction from the source's second moments, in a few dozen
// flops instead of an arc tangent and a division per edge.
//
// Derivation. For a point x with unit normal n in front of a planar source
// S (unit normal ns, height h = ns . (x - y) > 0 of x above its plane), and
// S wholly in front of x's tangent plane (no clipping), Lambert's factor is
//   F = (h / pi) int_S f(y - x) dA,   f(u) = (n . u) / |u|^4,
// since ns . (x - y) is the same h for every y of S. Expand f about the
// centroid c (u = c - x, r = |u|) along a direction t of the source's
// plane: |u + s t|^-4 = r^-4 sum_k C_k^(2)(-u.t/r) (s/r)^k (the Gegenbauer
// generating function, convergent for s < r), and |C_k^(2)| <= C_k =
// (k+1)(k+2)(k+3)/6. With n . (u + s t) = n . u + s (n . t), the k-th
// Taylor term of f is a homogeneous polynomial of degree k in d = s t
// bounded by r^(-3-k) (cos C_k + tau C_(k-1)) s^k, where cos = n . u / r
// and tau = |n - (n . ns) ns| >= |n . t|. Integrated over S:
//   - k = 0 is the point form F0 = (h / pi) A cos / r^3;
//   - k = 1 vanishes about the centroid;
//   - k = 2 is (h / pi) tr(H J) / 2 with H the Hessian of f at u and J the
//     source's second-moment tensor about c: the correction added here;
//   - k = 3 vanishes where S is centrally symmetric (a parallelogram);
//   - with M_k = int |y - c|^k dA <= rho^(k-2) M_2 (rho the source's radius
//     about c), the rest is at most
//       F0 m2 sum_(k >= K) (C_k + q C_(k-1)) sigma^k,
//     m2 = M_2 / (A rho^2) <= 1, q = tau / cos, sigma = rho / r, K = 4 on a
//     parallelogram and 3 otherwise.
// C_(k+1) / C_k = (k+4)/(k+1) <= 5/2 for k >= 1 bounds the tails by the
// geometric series C_K sigma^K / (1 - 5/2 sigma), so the sum is at most
// T_K = m2 sigma^K (C_K + q C_(K-1)) / (1 - 5/2 sigma). Relative to the
// exact F >= F0 (1 - T_2), with T_2 the same bound for the point form alone
// (K = 2), the bound is B = T_K / (1 - T_2): one division, and none to test
// B against a tolerance. On a square seen head-on (q = 0, m2 = 1/3) it is
// about 12 sigma^4: 1e-3 from r = 11 rho, 1e-4 from 19 rho; on a triangle
// (third order, m2 about 1/4) 1e-3 from r = 18 rho, 1e-4 from 38 rho. On
// random configurations the largest error was a quarter of the bound
// (test_far_field.cpp).
//
// The far field does not apply (farFieldFormFactor returns false) where x
// is on or behind the source's plane, where the source reaches x's tangent
// plane (n . u <= tau rho: a source crossing or touching the receiver's
// plane, where the exact factor clips it), or where sigma >= 0.35.
#pragma once

#include <hrad/core/lambert_kernel.h>
#include <hrad/core/math.h>

#include <cstddef>
#include <span>

namespace hrad {

/// A convex polygon prepared for the far-field form: its area, centroid,
/// radius about the centroid and second-moment tensor. One-sided, emitting
/// along `unitNormal`.
struct FarFieldSource {
    Vec3 centroid{0.0}, normal{0.0};
    double area = 0.0;
    double radius = 0.0;  ///< rho: the largest distance of a vertex from the centroid
    double m2 = 0.0;      ///< int |y - c|^2 dA / (area radius^2), in (0, 1]
    /// The second-moment tensor J = int (y - c)(y - c)^T dA: xx, yy, zz, xy, xz, yz.
    double J[6] = {0, 0, 0, 0, 0, 0};
    int order = 3;  ///< first Taylor order not integrated: 4 if centrally symmetric
    bool valid = false;

    FarFieldSource() = default;
    FarFieldSource(std::span<const Vec3> polygon, Vec3 unitNormal);
};

/// The far-field factor from point p (unit normal n) to `s` and the bound
/// on its error relative to the exact (Lambert) factor; applicable false
/// where the form does not apply (see the file comment), value and bound
/// then unset.
struct FarFieldEstimate {
    bool applicable = false;
    double value = 0.0;
    double bound = kInf;
};
FarFieldEstimate farFieldEstimate(const FarFieldSource& s, Vec3 p, Vec3 n);

/// The far field of one source at many points of one normal within one
/// tolerance: what the points share (tau, the nearest distance the
/// tolerance allows) computed once. evaluate(p, F, bound) is
/// farFieldFormFactor(s, p, n, relTol, F, bound).
class FarFieldEvaluator {
  public:
    FarFieldEvaluator() = default;
    /// `s` must outlive the evaluator.
    FarFieldEvaluator(const FarFieldSource& s, Vec3 n, double relTol);
    bool evaluate(Vec3 p, double& F, double* bound = nullptr) const;
    bool operator()(Vec3 p, double& F, double* bound = nullptr) const {
        return evaluate(p, F, bound);
    }

  private:
    const FarFieldSource* s_ = nullptr;
    Vec3 n_{0.0};
    double tol_ = 0.0, tau_ = 0.0, r2Min_ = kInf;
    bool on_ = false;
};

/// F = the far-field factor where it applies with a bound at most
/// `relTol` (into *bound if given); returns false (F untouched) elsewhere.
/// The decision and value of farFieldEstimate, with the points too near
/// for the tolerance refused before the bound is computed.
bool farFieldFormFactor(const FarFieldSource& s, Vec3 p, Vec3 n, double relTol, double& F,
                        double* bound = nullptr);

/// The distance from a polygon's vertex mean within which no point can
/// take its far field within relTol, for a polygon of radius `radius`
/// about its vertex mean (the test of farFieldMayApply).
double farFieldMinDistance(double radius, double relTol);

/// A cheap test before a FarFieldSource is built: false where no point of
/// p[0..count) can take the far field of `poly` within relTol (from the
/// polygon's vertex mean and radius; see far_field.cpp for its one
/// assumption, on the polygon's second moment).
bool farFieldMayApply(std::span<const Vec3> poly, const Vec3* p, std::size_t count,
                      double relTol);

/// out[i] = Lambert's factor from p[i] (unit normal n) to `s` for i <
/// count, as lambertFormFactors, except at the points where the far-field
/// form applies with a bound at most `relTol`, which take it. relTol <= 0
/// gives lambertFormFactors bit for bit. Each value depends on its point
/// alone (not on the batch). Returns how many points took the far field;
/// `maxBound`, if given, is raised to the largest bound taken.
std::size_t formFactorsWithFarField(const LambertSource& s, const FarFieldSource& far,
                                    double relTol, const Vec3* p, std::size_t count, Vec3 n,
                                    double* out, double* maxBound = nullptr);

/// The relative bound of the series tail from order `order` (2 for the
/// point form, 3 or 4 for the corrected form) at sigma = rho / r and q =
/// tau / cos, times m2: exposed for the tests.
double farFieldTailBound(int order, double sigma, double q, double m2);

}  // namespace hrad
