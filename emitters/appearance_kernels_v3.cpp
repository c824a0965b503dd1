// appearance_kernels.h's kernels built for AVX2 + FMA (x86-64-v3); cmake/SimdKernels.cmake sets this file's flags.
#define WINDFX_SIMD_NAMESPACE simd_v3
#define WINDFX_SIMD_NAME "avx2"
#include "emitters/appearance_kernels_impl.h"
