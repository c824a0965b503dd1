// implicit_kernels.h's kernels built for the compiler's baseline; cmake/SimdKernels.cmake sets this file's flags.
#define WINDFX_SIMD_NAMESPACE simd_portable
#define WINDFX_SIMD_NAME "portable"
#include "engine/sim/schemes/implicit_kernels_impl.h"
