#include "core/simd_dispatch.h"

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
    __builtin_cpu_init();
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
    __builtin_cpu_init();
    return __builtin_cpu_supports("x86-64-v4");
#endif
}
#endif

SimdLevel chooseLevel()
{
    SimdLevel available[3];
    const std::size_t count = availableSimdLevels(available);
    if (const char* wanted = std::getenv("WINDFX_SIMD"); wanted && *wanted) {
        for (std::size_t i = 0; i < count; ++i)
            if (simdLevelName(available[i]) == wanted) return available[i];
        // A benchmark or test asked for a level this machine cannot run: say so, never crash.
        std::fprintf(stderr, "windfx: WINDFX_SIMD=%s is not available on this CPU; using %s\n", wanted,
                     std::string(simdLevelName(available[0])).c_str());
    }
    return available[0];
}

}  // namespace

std::string_view simdLevelName(SimdLevel level)
{
    switch (level) {
        case SimdLevel::Avx512:
            return "avx512";
        case SimdLevel::Avx2:
            return "avx2";
        case SimdLevel::Portable:
            break;
    }
    return "portable";
}

std::size_t availableSimdLevels(SimdLevel out[3])
{
    std::size_t count = 0;
#if (defined(__x86_64__) || defined(__i386__)) && defined(WINDFX_SIMD_V4)
    if (cpuHasV4()) out[count++] = SimdLevel::Avx512;
#endif
#if (defined(__x86_64__) || defined(__i386__)) && defined(WINDFX_SIMD_V3)
    if (cpuHasV3()) out[count++] = SimdLevel::Avx2;
#endif
    out[count++] = SimdLevel::Portable;
    return count;
}

SimdLevel chosenSimdLevel()
{
    static const SimdLevel chosen = chooseLevel();
    return chosen;
}

}  // namespace windfx
