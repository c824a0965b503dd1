// The SIMD kernels built for AVX2 + FMA (x86-64-v3); fields/CMakeLists.txt sets this file's flags.
#define WINDFX_SIMD_NAMESPACE simd_v3
#define WINDFX_SIMD_NAME "avx2"
#include "fields/simd_kernels_impl.h"
