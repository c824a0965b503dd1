// appearance_kernels.h's kernels built for AVX-512 (x86-64-v4); cmake/SimdKernels.cmake sets this file's flags.
#define WINDFX_SIMD_NAMESPACE simd_v4
#define WINDFX_SIMD_NAME "avx512"
#include "emitters/appearance_kernels_impl.h"
