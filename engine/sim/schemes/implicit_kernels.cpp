#include "engine/sim/schemes/implicit_kernels.h"

#include "core/simd_dispatch.h"

namespace windfx {

namespace {

#if defined(WINDFX_SIMD_V4)
const ImplicitKernels* const kAvx512 = &simd_v4::kImplicitKernels;
const ImplicitKernels* const kAvx2 = &simd_v3::kImplicitKernels;
#else
const ImplicitKernels* const kAvx512 = nullptr;
const ImplicitKernels* const kAvx2 = nullptr;
#endif

}  // namespace

std::size_t availableImplicitKernels(const ImplicitKernels* out[3])
{
    return availableSimdKernels(kAvx512, kAvx2, simd_portable::kImplicitKernels, out);
}

const ImplicitKernels& implicitKernels()
{
    static const ImplicitKernels& chosen = chooseSimdKernels(kAvx512, kAvx2, simd_portable::kImplicitKernels);
    return chosen;
}

}  // namespace windfx
