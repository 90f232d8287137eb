// The body of Lambert's SIMD kernel, instantiated once per instruction set
// (lambert_kernel.cpp for SSE2, lambert_kernel_avx2.cpp for AVX2). Only
// xsimd and plain arrays here: a translation unit compiled with -mavx2 must
// not instantiate inline functions (glm, the standard library) that the
// rest of the program could then pick up.
#pragma once

#include <xsimd/xsimd.hpp>

#include <cstddef>

namespace hrad::lambert_simd {

/// The polygon and receiver normal in plain arrays; `vn[i]` = v_i . n.
struct Input {
    int k;
    const double *x, *y, *z;     ///< vertices
    const double *ex, *ey, *ez;  ///< edges v_i+1 - v_i
    const double* vn;
    double nx, ny, nz;  ///< receiver normal
    double sx, sy, sz;  ///< source normal
    double s0n;         ///< v_0 . source normal
    const double* px;   ///< points, structure of arrays
    const double *py, *pz;
    std::size_t count;
    double* out;
    unsigned char* clip;  ///< set where the receiver's hemisphere cuts the source
};

/// gamma = atan2(s, d) for s >= 0, times w = nc / s, with one division for
/// both: the octant reduction of Cephes (an argument above tan(pi/8) becomes
/// (m - M) / (m + M) about pi/4) folded into the quotient, then an odd
/// polynomial in u (a Chebyshev fit of atan(u) / u in u^2 on
/// |u| <= tan(pi/8), within 2e-16 relative). Lanes with s = 0 are NaN.
template <class B>
B atan2Times(B s, B d, B nc) {
    const B ad = xsimd::abs(d);
    const B mn = xsimd::min(s, ad), mx = xsimd::max(s, ad);
    const auto octant = mn > B(0.41421356237309503) * mx;
    const B num = xsimd::select(octant, mn - mx, mn);
    const B den = xsimd::select(octant, mn + mx, mx);
    const B inv = B(1.0) / (den * s);
    const B u = num * s * inv;
    const B w = nc * den * inv;
    const B z = u * u;
    B p(-0.017805397205419446);
    p = p * z + B(0.03796525745386593);
    p = p * z + B(-0.05035102456601552);
    p = p * z + B(0.05846878297330872);
    p = p * z + B(-0.06662951813629191);
    p = p * z + B(0.07692045330902225);
    p = p * z + B(-0.09090896809064027);
    p = p * z + B(0.11111110744919658);
    p = p * z + B(-0.14285714279250245);
    p = p * z + B(0.19999999999940893);
    p = p * z + B(-0.3333333333333312);
    B a = u * p * z + u;
    a = xsimd::select(octant, a + B(0.78539816339744831), a);
    a = xsimd::select(s > ad, B(1.5707963267948966) - a, a);
    a = xsimd::select(d < B(0.0), B(3.1415926535897931) - a, a);
    return a * w;
}

template <class Arch>
void evaluate(const Input& in) {
    using B = xsimd::batch<double, Arch>;
    constexpr std::size_t W = B::size;
    const B nx(in.nx), ny(in.ny), nz(in.nz);
    const B zero(0.0);
    const B scale(-0.5 / 3.14159265358979323846);
    for (std::size_t i0 = 0; i0 < in.count; i0 += W) {
        // The last chunk repeats its last point in the lanes past count.
        alignas(64) double bx[W], by[W], bz[W];
        for (std::size_t l = 0; l < W; ++l) {
            const std::size_t i = i0 + l < in.count ? i0 + l : in.count - 1;
            bx[l] = in.px[i];
            by[l] = in.py[i];
            bz[l] = in.pz[i];
        }
        const B px = B::load_aligned(bx), py = B::load_aligned(by), pz = B::load_aligned(bz);
        // Height above the source's plane (> 0 in front), and the source's
        // extent along the receiver's normal.
        const B h = px * B(in.sx) + py * B(in.sy) + pz * B(in.sz) - B(in.s0n);
        const B pn = px * nx + py * ny + pz * nz;
        B hmin(B(in.vn[0]) - pn), hmax(hmin);
        for (int j = 1; j < in.k; ++j) {
            const B hv = B(in.vn[j]) - pn;
            hmin = xsimd::min(hmin, hv);
            hmax = xsimd::max(hmax, hv);
        }
        const B offset = B(1e-10) * h;
        const auto front = (h > zero) && (hmax > offset);
        const auto cut = front && (hmin < -offset);
        B sum = zero;
        // R_i x R_i+1 = R_i x E_i with the edge E_i = v_i+1 - v_i: no
        // cancellation between the nearly parallel rays of a far source.
        for (int j = 0; j < in.k; ++j) {
            const B ax = B(in.x[j]) - px, ay = B(in.y[j]) - py, az = B(in.z[j]) - pz;
            const B ex(in.ex[j]), ey(in.ey[j]), ez(in.ez[j]);
            const B cx = ay * ez - az * ey, cy = az * ex - ax * ez, cz = ax * ey - ay * ex;
            const B s = xsimd::sqrt(cx * cx + cy * cy + cz * cz);
            const B d = ax * (ax + ex) + ay * (ay + ey) + az * (az + ez);
            const B nc = nx * cx + ny * cy + nz * cz;
            const B term = atan2Times(s, d, nc);
            sum += xsimd::select(s > zero, term, zero);
        }
        const B f = xsimd::select(front, xsimd::max(sum * scale, zero), zero);
        alignas(64) double bf[W];
        alignas(64) double bc[W];
        f.store_aligned(bf);
        xsimd::select(cut, B(1.0), zero).store_aligned(bc);
        for (std::size_t l = 0; l < W && i0 + l < in.count; ++l) {
            in.out[i0 + l] = bf[l];
            in.clip[i0 + l] = bc[l] != 0.0;
        }
    }
}

void evaluateAvx2(const Input& in);

}  // namespace hrad::lambert_simd
