// appearance_kernels.h's kernels built for the baseline; cmake/SimdKernels.cmake sets this file's flags.
#define WINDFX_SIMD_NAMESPACE simd_portable
#define WINDFX_SIMD_NAME "portable"
#include "emitters/appearance_kernels_impl.h"
