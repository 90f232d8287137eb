// Lambert's point-to-polygon factor at many points: SoA staging, the choice
// of instruction set, and the reference form for points whose hemisphere
// cuts the source.
#include <hrad/core/form_factor.h>
#include <hrad/core/lambert_kernel.h>

#include "lambert_kernel_impl.h"

#include <algorithm>

namespace hrad {

LambertSource::LambertSource(std::span<const Vec3> polygon, Vec3 unitNormal)
    : normal(unitNormal), poly(polygon) {
    if (polygon.size() < 3 || polygon.size() > std::size_t(kMaxVertices)) return;
    k = int(polygon.size());
    // Zeros past k: the kernel by edges loads whole batches of them.
    for (int i = k; i < kMaxVertices; ++i) x[i] = y[i] = z[i] = ex[i] = ey[i] = ez[i] = 0.0;
    for (int i = 0; i < k; ++i) {
        const Vec3 v = polygon[std::size_t(i)], e = polygon[std::size_t((i + 1) % k)] - v;
        x[i] = v.x;
        y[i] = v.y;
        z[i] = v.z;
        ex[i] = e.x;
        ey[i] = e.y;
        ez[i] = e.z;
    }
}

namespace {

using Kernel = void (*)(const lambert_simd::Input&);

lambert_simd::Input input(const LambertSource& s, const double* vn, Vec3 n, const double* px,
                          const double* py, const double* pz, std::size_t m, double* out,
                          unsigned char* clip) {
    lambert_simd::Input in{};
    in.k = s.k;
    in.x = s.x;
    in.y = s.y;
    in.z = s.z;
    in.ex = s.ex;
    in.ey = s.ey;
    in.ez = s.ez;
    in.vn = vn;
    in.nx = n.x;
    in.ny = n.y;
    in.nz = n.z;
    in.sx = s.normal.x;
    in.sy = s.normal.y;
    in.sz = s.normal.z;
    in.s0n = s.x[0] * s.normal.x + s.y[0] * s.normal.y + s.z[0] * s.normal.z;
    in.px = px;
    in.py = py;
    in.pz = pz;
    in.count = m;
    in.out = out;
    in.clip = clip;
    return in;
}

bool hasAvx2() {
#if defined(HRAD_LAMBERT_AVX2)
    return xsimd::available_architectures().avx2;
#else
    return false;
#endif
}

Kernel widest() {
    static const Kernel k =
        hasAvx2() ? &lambert_simd::evaluateAvx2 : &lambert_simd::evaluate<xsimd::sse2>;
    return k;
}

/// The kernel with the edges in the lanes, for one or two points.
Kernel widestByEdges() {
    static const Kernel k = hasAvx2() ? &lambert_simd::evaluateByEdgesAvx2
                                      : &lambert_simd::evaluateByEdges<xsimd::sse2>;
    return k;
}

/// Points whose tangent plane cuts the source take the reference form,
/// which clips the source first.
void run(Kernel kernel, const LambertSource& s, const Vec3* p, std::size_t count, Vec3 n,
         double* out) {
    if (s.k == 0) {
        for (std::size_t i = 0; i < count; ++i)
            out[i] =
                s.poly.size() < 3 ? 0.0 : pointPolygonFormFactor(p[i], n, s.poly, s.normal, false);
        return;
    }
    double vn[LambertSource::kMaxVertices];
    for (int j = 0; j < s.k; ++j) vn[j] = s.x[j] * n.x + s.y[j] * n.y + s.z[j] * n.z;
    constexpr std::size_t kChunk = 64;
    double px[kChunk], py[kChunk], pz[kChunk];
    unsigned char clip[kChunk];
    for (std::size_t i0 = 0; i0 < count; i0 += kChunk) {
        const std::size_t m = std::min(kChunk, count - i0);
        for (std::size_t i = 0; i < m; ++i) {
            px[i] = p[i0 + i].x;
            py[i] = p[i0 + i].y;
            pz[i] = p[i0 + i].z;
        }
        const lambert_simd::Input in = input(s, vn, n, px, py, pz, m, out + i0, clip);
        kernel(in);
        for (std::size_t i = 0; i < m; ++i)
            if (clip[i])
                out[i0 + i] = pointPolygonFormFactor(p[i0 + i], n, s.poly, s.normal, false);
    }
}

}  // namespace

void lambertFormFactors(const LambertSource& s, const Vec3* p, std::size_t count, Vec3 n,
                        double* out) {
    // One or two points take the edges in the lanes; all lanes round alike.
    run(count <= 2 ? widestByEdges() : widest(), s, p, count, n, out);
}

const char* lambertKernelArch() {
    return hasAvx2() ? "avx2" : "sse2";
}

namespace detail {
void lambertFormFactorsWith(int arch, const LambertSource& s, const Vec3* p, std::size_t count,
                            Vec3 n, double* out) {
    run(arch == 1   ? &lambert_simd::evaluate<xsimd::sse2>
        : arch == 2 ? widestByEdges()
        : arch == 3 ? &lambert_simd::evaluateByEdges<xsimd::sse2>
                    : widest(),
        s, p, count, n, out);
}
}  // namespace detail

}  // namespace hrad
