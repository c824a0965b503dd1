#include "fields/simd_kernels.h"

#include <cstdio>
#include <cstdlib>
#include <string>

namespace windfx {

namespace {

bool cpuRuns(const SimdKernels& kernels)
{
#if defined(__x86_64__) || defined(__i386__)
    __builtin_cpu_init();
#if defined(WINDFX_SIMD_V4)
    if (&kernels == &simd_v4::kKernels) return __builtin_cpu_supports("x86-64-v4");
#endif
#if defined(WINDFX_SIMD_V3)
    if (&kernels == &simd_v3::kKernels) return __builtin_cpu_supports("x86-64-v3");
#endif
#endif
    return &kernels == &simd_portable::kKernels;
}

const SimdKernels& chooseKernels()
{
    const SimdKernels* available[3];
    const std::size_t count = availableSimdKernels(available);
    if (const char* wanted = std::getenv("WINDFX_SIMD"); wanted && *wanted) {
        for (std::size_t i = 0; i < count; ++i)
            if (available[i]->name == wanted) return *available[i];
        // A benchmark or test asked for a path this machine cannot run: say so, never crash.
        std::fprintf(stderr, "windfx: WINDFX_SIMD=%s is not available on this CPU; using %s\n", wanted,
                     std::string(available[0]->name).c_str());
    }
    return *available[0];
}

}  // namespace

std::size_t availableSimdKernels(const SimdKernels* out[3])
{
    std::size_t count = 0;
#if defined(WINDFX_SIMD_V4)
    if (cpuRuns(simd_v4::kKernels)) out[count++] = &simd_v4::kKernels;
#endif
#if defined(WINDFX_SIMD_V3)
    if (cpuRuns(simd_v3::kKernels)) out[count++] = &simd_v3::kKernels;
#endif
    out[count++] = &simd_portable::kKernels;
    return count;
}

const SimdKernels& simdKernels()
{
    static const SimdKernels& chosen = chooseKernels();
    return chosen;
}

}  // namespace windfx
