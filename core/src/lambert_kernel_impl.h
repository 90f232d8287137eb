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
inline __attribute__((always_inline)) B atan2Times(B s, B d, B nc) {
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

/// Lambert's sum at the U * W points from i0 (U batches of W lanes; the
/// lanes past count repeat the last point), the U batches interleaved
/// edge by edge: independent chains of the arc tangent's polynomial for the
/// out-of-order core, each lane's arithmetic unchanged.
template <class Arch, int U>
void evaluateBlock(const Input& in, std::size_t i0) {
    using B = xsimd::batch<double, Arch>;
    constexpr std::size_t W = B::size;
    const B nx(in.nx), ny(in.ny), nz(in.nz);
    const B zero(0.0);
    const B scale(-0.5 / 3.14159265358979323846);
    alignas(64) double bx[U * W], by[U * W], bz[U * W];
    for (std::size_t l = 0; l < U * W; ++l) {
        const std::size_t i = i0 + l < in.count ? i0 + l : in.count - 1;
        bx[l] = in.px[i];
        by[l] = in.py[i];
        bz[l] = in.pz[i];
    }
    B px[U], py[U], pz[U], hmin[U], hmax[U], sum[U];
    for (int u = 0; u < U; ++u) {
        px[u] = B::load_aligned(bx + u * W);
        py[u] = B::load_aligned(by + u * W);
        pz[u] = B::load_aligned(bz + u * W);
        const B pn = px[u] * nx + py[u] * ny + pz[u] * nz;
        hmin[u] = B(in.vn[0]) - pn;
        hmax[u] = hmin[u];
        for (int j = 1; j < in.k; ++j) {
            const B hv = B(in.vn[j]) - pn;
            hmin[u] = xsimd::min(hmin[u], hv);
            hmax[u] = xsimd::max(hmax[u], hv);
        }
        sum[u] = zero;
    }
    // R_i x R_i+1 = R_i x E_i with the edge E_i = v_i+1 - v_i: no
    // cancellation between the nearly parallel rays of a far source.
    for (int j = 0; j < in.k; ++j) {
        const B vx(in.x[j]), vy(in.y[j]), vz(in.z[j]);
        const B ex(in.ex[j]), ey(in.ey[j]), ez(in.ez[j]);
        for (int u = 0; u < U; ++u) {
            const B ax = vx - px[u], ay = vy - py[u], az = vz - pz[u];
            const B cx = ay * ez - az * ey, cy = az * ex - ax * ez, cz = ax * ey - ay * ex;
            const B s = xsimd::sqrt(cx * cx + cy * cy + cz * cz);
            const B d = ax * (ax + ex) + ay * (ay + ey) + az * (az + ez);
            const B nc = nx * cx + ny * cy + nz * cz;
            const B term = atan2Times(s, d, nc);
            sum[u] += xsimd::select(s > zero, term, zero);
        }
    }
    for (int u = 0; u < U; ++u) {
        // Height above the source's plane (> 0 in front), and the source's
        // extent along the receiver's normal.
        const B h = px[u] * B(in.sx) + py[u] * B(in.sy) + pz[u] * B(in.sz) - B(in.s0n);
        const B offset = B(1e-10) * h;
        const auto front = (h > zero) && (hmax[u] > offset);
        const auto cut = front && (hmin[u] < -offset);
        const B f = xsimd::select(front, xsimd::max(sum[u] * scale, zero), zero);
        alignas(64) double bf[W];
        alignas(64) double bc[W];
        f.store_aligned(bf);
        xsimd::select(cut, B(1.0), zero).store_aligned(bc);
        for (std::size_t l = 0; l < W && i0 + u * W + l < in.count; ++l) {
            in.out[i0 + u * W + l] = bf[l];
            in.clip[i0 + u * W + l] = bc[l] != 0.0;
        }
    }
}

/// Lambert's sum at every point, two batches at a time.
template <class Arch>
void evaluate(const Input& in) {
    constexpr std::size_t W = xsimd::batch<double, Arch>::size;
    std::size_t i0 = 0;
    for (; i0 + W < in.count; i0 += 2 * W) evaluateBlock<Arch, 2>(in, i0);
    for (; i0 < in.count; i0 += W) evaluateBlock<Arch, 1>(in, i0);
}

/// The same sums with the edges in the lanes, one point at a time: for one
/// or two points, which would leave most point lanes empty. Each edge's
/// term is the point lanes' to the bit (the same arithmetic in a lane), and
/// the terms are summed in edge order as there. Needs the vertex and edge
/// arrays padded with zeros to a multiple of the lane count (the padded
/// lanes have s = 0 and are not summed).
template <class Arch>
void evaluateByEdges(const Input& in) {
    using B = xsimd::batch<double, Arch>;
    constexpr int W = int(B::size);
    const B nx(in.nx), ny(in.ny), nz(in.nz);
    const B zero(0.0);
    const B scale(-0.5 / 3.14159265358979323846);
    for (std::size_t i = 0; i < in.count; ++i) {
        const double qx = in.px[i], qy = in.py[i], qz = in.pz[i];
        const B px(qx), py(qy), pz(qz);
        alignas(64) double terms[2 * 8];
        alignas(64) double open[2 * 8];
        for (int j0 = 0; j0 < in.k; j0 += W) {
            const B ax = B::load_unaligned(in.x + j0) - px;
            const B ay = B::load_unaligned(in.y + j0) - py;
            const B az = B::load_unaligned(in.z + j0) - pz;
            const B ex = B::load_unaligned(in.ex + j0), ey = B::load_unaligned(in.ey + j0),
                    ez = B::load_unaligned(in.ez + j0);
            const B cx = ay * ez - az * ey, cy = az * ex - ax * ez, cz = ax * ey - ay * ex;
            const B s = xsimd::sqrt(cx * cx + cy * cy + cz * cz);
            const B d = ax * (ax + ex) + ay * (ay + ey) + az * (az + ez);
            const B nc = nx * cx + ny * cy + nz * cz;
            atan2Times(s, d, nc).store_aligned(terms + j0);
            xsimd::select(s > zero, B(1.0), zero).store_aligned(open + j0);
        }
        // The point lanes' reductions in their order.
        const B pn = px * nx + py * ny + pz * nz;
        B hmin(B(in.vn[0]) - pn), hmax(hmin), sum(zero);
        for (int j = 1; j < in.k; ++j) {
            const B hv = B(in.vn[j]) - pn;
            hmin = xsimd::min(hmin, hv);
            hmax = xsimd::max(hmax, hv);
        }
        for (int j = 0; j < in.k; ++j) sum += B(open[j] != 0.0 ? terms[j] : 0.0);
        const B h = px * B(in.sx) + py * B(in.sy) + pz * B(in.sz) - B(in.s0n);
        const B offset = B(1e-10) * h;
        const auto front = (h > zero) && (hmax > offset);
        const auto cut = front && (hmin < -offset);
        const B f = xsimd::select(front, xsimd::max(sum * scale, zero), zero);
        in.out[i] = f.get(0);
        in.clip[i] = xsimd::select(cut, B(1.0), zero).get(0) != 0.0;
    }
}

void evaluateAvx2(const Input& in);
void evaluateByEdgesAvx2(const Input& in);

}  // namespace hrad::lambert_simd
