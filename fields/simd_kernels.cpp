#include "fields/simd_kernels.h"

#include <cstdio>
#include <cstdlib>
#include <string>

namespace windfx {

namespace {

#if (defined(__x86_64__) || defined(__i386__)) && (defined(WINDFX_SIMD_V3) || defined(WINDFX_SIMD_V4))
// GCC knows the micro-architecture levels by name; clang 14 (the fuzz build) does not, so it
// asks for the features each level adds that our kernels use.
bool cpuHasV3()
{
#if defined(__clang__)
    return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") && __builtin_cpu_supports("bmi2");
#else
    return __builtin_cpu_supports("x86-64-v3");
#endif
}
#endif

#if (defined(__x86_64__) || defined(__i386__)) && defined(WINDFX_SIMD_V4)
bool cpuHasV4()
{
#if defined(__clang__)
    return cpuHasV3() && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
           __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl");
#else
    return __builtin_cpu_supports("x86-64-v4");
#endif
}
#endif

bool cpuRuns(const SimdKernels& kernels)
{
#if defined(__x86_64__) || defined(__i386__)
    __builtin_cpu_init();
#if defined(WINDFX_SIMD_V4)
    if (&kernels == &simd_v4::kKernels) return cpuHasV4();
#endif
#if defined(WINDFX_SIMD_V3)
    if (&kernels == &simd_v3::kKernels) return cpuHasV3();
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
