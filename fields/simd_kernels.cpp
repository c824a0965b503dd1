#include "fields/simd_kernels.h"

#include "core/simd_dispatch.h"

namespace windfx {

namespace {

#if defined(WINDFX_SIMD_V4)
const SimdKernels* const kAvx512 = &simd_v4::kKernels;
const SimdKernels* const kAvx2 = &simd_v3::kKernels;
#else
const SimdKernels* const kAvx512 = nullptr;
const SimdKernels* const kAvx2 = nullptr;
#endif

}  // namespace

std::size_t availableSimdKernels(const SimdKernels* out[3])
{
    return windfx::availableSimdKernels(kAvx512, kAvx2, simd_portable::kKernels, out);
}

const SimdKernels& simdKernels()
{
    static const SimdKernels& chosen = chooseSimdKernels(kAvx512, kAvx2, simd_portable::kKernels);
    return chosen;
}

}  // namespace windfx
