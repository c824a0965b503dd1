#include "engine/sim/reap_kernels.h"

#include "core/simd_dispatch.h"

namespace windfx {

namespace {

#if defined(WINDFX_SIMD_V4)
const ReapKernels* const kAvx512 = &simd_v4::kReapKernels;
const ReapKernels* const kAvx2 = &simd_v3::kReapKernels;
#else
const ReapKernels* const kAvx512 = nullptr;
const ReapKernels* const kAvx2 = nullptr;
#endif

}  // namespace

std::size_t availableReapKernels(const ReapKernels* out[3])
{
    return availableSimdKernels(kAvx512, kAvx2, simd_portable::kReapKernels, out);
}

const ReapKernels& reapKernels()
{
    static const ReapKernels& chosen = chooseSimdKernels(kAvx512, kAvx2, simd_portable::kReapKernels);
    return chosen;
}

}  // namespace windfx
