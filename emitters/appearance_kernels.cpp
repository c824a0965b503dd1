#include "emitters/appearance_kernels.h"

#include "core/simd_dispatch.h"

namespace windfx {

namespace {

#if defined(WINDFX_SIMD_V4)
const AppearanceKernels* const kAvx512 = &simd_v4::kAppearanceKernels;
const AppearanceKernels* const kAvx2 = &simd_v3::kAppearanceKernels;
#else
const AppearanceKernels* const kAvx512 = nullptr;
const AppearanceKernels* const kAvx2 = nullptr;
#endif

}  // namespace

std::size_t availableAppearanceKernels(const AppearanceKernels* out[3])
{
    return availableSimdKernels(kAvx512, kAvx2, simd_portable::kAppearanceKernels, out);
}

const AppearanceKernels& appearanceKernels()
{
    static const AppearanceKernels& chosen = chooseSimdKernels(kAvx512, kAvx2, simd_portable::kAppearanceKernels);
    return chosen;
}

}  // namespace windfx
