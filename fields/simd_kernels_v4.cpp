// The SIMD kernels built for AVX-512 (x86-64-v4); fields/CMakeLists.txt sets this file's flags.
#define WINDFX_SIMD_NAMESPACE simd_v4
#define WINDFX_SIMD_NAME "avx512"
#include "fields/simd_kernels_impl.h"
