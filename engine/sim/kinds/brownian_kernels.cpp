#include "engine/sim/kinds/brownian_kernels.h"

#include "core/simd_dispatch.h"

namespace windfx {

namespace {

#if defined(WINDFX_SIMD_V4)
const BrownianKernels* const kAvx512 = &simd_v4::kBrownianKernels;
const BrownianKernels* const kAvx2 = &simd_v3::kBrownianKernels;
#else
const BrownianKernels* const kAvx512 = nullptr;
const BrownianKernels* const kAvx2 = nullptr;
#endif

}  // namespace

std::size_t availableBrownianKernels(const BrownianKernels* out[3])
{
    return availableSimdKernels(kAvx512, kAvx2, simd_portable::kBrownianKernels, out);
}

const BrownianKernels& brownianKernels()
{
    static const BrownianKernels& chosen = chooseSimdKernels(kAvx512, kAvx2, simd_portable::kBrownianKernels);
    return chosen;
}

}  // namespace windfx
