// The SIMD kernels built for the compiler's baseline instruction set; fields/CMakeLists.txt sets this file's flags.
#define WINDFX_SIMD_NAMESPACE simd_portable
#define WINDFX_SIMD_NAME "portable"
#include "fields/simd_kernels_impl.h"
