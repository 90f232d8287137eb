// Lambert's point-to-polygon form factor at many points at once: the hot
// loop of every link quadrature, oracle and final gather. The polygon is
// prepared once (its vertices in structure-of-arrays form); the points are
// evaluated in SIMD lanes (xsimd; AVX2 where the processor has it, SSE2
// otherwise), each lane doing exactly the scalar arithmetic, so a value does
// not depend on the lane width, on which lane it fell in, or on how many
// points were evaluated together. One or two points take the edges in the
// lanes instead (the same terms, summed in the same order).
//
// Against pointPolygonFormFactor (the reference form, which stays in
// form_factor.h) the kernel differs only by rounding: the edge rays are not
// normalised (gamma_i = atan2(|R_i x R_i+1|, R_i . R_i+1) is scale-free, and
// R_i x R_i+1 is taken as R_i x (v_i+1 - v_i), which keeps its digits for a
// far source where the reference form cancels), the
// arc tangent is a polynomial within 2e-16 that shares its one division with
// the term's 1/|R_i x R_i+1| (lambert_kernel_impl.h), and a source whose vertices
// lie within the clip offset of the receiver's tangent plane is not clipped
// (the slice it would remove subtends less than 1e-10 of the angle). Points
// whose hemisphere really cuts the source are handed to the reference form,
// which clips it first.
#pragma once

#include <hrad/core/math.h>

#include <cstddef>
#include <span>

namespace hrad {

/// A convex polygon prepared for Lambert's formula: counter-clockwise about
/// its unit emitting normal, one-sided (a point behind it receives 0).
struct LambertSource {
    static constexpr int kMaxVertices = 8;
    int k = 0;  ///< vertex count; 0 if the polygon has more than kMaxVertices
    double x[kMaxVertices], y[kMaxVertices], z[kMaxVertices];     ///< vertices
    double ex[kMaxVertices], ey[kMaxVertices], ez[kMaxVertices];  ///< edges v_i+1 - v_i
    Vec3 normal{0.0};
    std::span<const Vec3> poly;  ///< the caller's vertices (must outlive this)

    LambertSource(std::span<const Vec3> polygon, Vec3 unitNormal);
};

/// out[i] = the one-sided Lambert factor from point p[i] (unit normal n) to
/// `s`, for i < count: pointPolygonFormFactor(p[i], n, s.poly, s.normal,
/// false) up to rounding (see the file comment).
void lambertFormFactors(const LambertSource& s, const Vec3* p, std::size_t count, Vec3 n,
                        double* out);

/// One point; bit-identical to the same point in lambertFormFactors.
inline double lambertFormFactor(const LambertSource& s, Vec3 p, Vec3 n) {
    double f;
    lambertFormFactors(s, &p, 1, n, &f);
    return f;
}

/// The SIMD instruction set lambertFormFactors uses on this processor
/// ("avx2" or "sse2"), for benchmarks and statistics.
const char* lambertKernelArch();

namespace detail {
/// The kernel with a given lane set, for the tests that compare them:
/// 0 = the widest available, 1 = SSE2, 2 = the widest with the edges in
/// the lanes (one point at a time, as for one or two points), 3 = SSE2
/// with the edges in the lanes.
void lambertFormFactorsWith(int arch, const LambertSource& s, const Vec3* p, std::size_t count,
                            Vec3 n, double* out);
}  // namespace detail

}  // namespace hrad
