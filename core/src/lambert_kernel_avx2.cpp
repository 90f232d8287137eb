// Lambert's SIMD kernel for AVX2 (four lanes). Compiled with -mavx2 and
// without FMA, so each lane rounds exactly as the SSE2 kernel does; called
// only where the processor reports AVX2.
#include "lambert_kernel_impl.h"

namespace hrad::lambert_simd {

void evaluateAvx2(const Input& in) {
#if defined(__AVX2__)
    evaluate<xsimd::avx2>(in);
#else
    evaluate<xsimd::sse2>(in);
#endif
}

void evaluateByEdgesAvx2(const Input& in) {
#if defined(__AVX2__)
    evaluateByEdges<xsimd::avx2>(in);
#else
    evaluateByEdges<xsimd::sse2>(in);
#endif
}

}  // namespace hrad::lambert_simd
