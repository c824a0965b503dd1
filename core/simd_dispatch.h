#pragma once
// The instruction sets windfx's explicitly vectorised kernels are compiled for, and the one this
// CPU runs, chosen once for the whole process. Each room that has kernels (fields/ the wind,
// engine/sim/schemes the implicit solve, engine/sim/kinds the Brownian kicks, engine/sim reaping)
// compiles one implementation header three times — for AVX-512 (x86-64-v4), AVX2 + FMA (x86-64-v3)
// and the compiler's baseline (cmake/SimdKernels.cmake) — into a table of function pointers per
// level, and picks its table with chooseSimdKernels. So one binary runs everywhere and uses what
// the CPU has, and every room runs the same level.
//
// WINDFX_SIMD=avx512|avx2|portable in the environment picks a level (for tests and benchmarks);
// a level the CPU lacks is refused with a warning, the best one running instead.
#include <cstddef>
#include <string_view>

namespace windfx {

enum class SimdLevel { Avx512, Avx2, Portable };

std::string_view simdLevelName(SimdLevel level);

/// The levels this build has kernels for and this CPU runs, best first; Portable always.
std::size_t availableSimdLevels(SimdLevel out[3]);

/// The best available level, or the one WINDFX_SIMD names; chosen on the first call.
SimdLevel chosenSimdLevel();

/// A room's table for the chosen level; `avx512` and `avx2` are null when not built.
template <class Table>
const Table& chooseSimdKernels(const Table* avx512, const Table* avx2, const Table& portable)
{
    switch (chosenSimdLevel()) {
        case SimdLevel::Avx512:
            return avx512 ? *avx512 : portable;
        case SimdLevel::Avx2:
            return avx2 ? *avx2 : portable;
        case SimdLevel::Portable:
            break;
    }
    return portable;
}

/// Every available level's table, best first (for tests that compare them).
template <class Table>
std::size_t availableSimdKernels(const Table* avx512, const Table* avx2, const Table& portable, const Table* out[3])
{
    SimdLevel levels[3];
    const std::size_t n = availableSimdLevels(levels);
    std::size_t count = 0;
    for (std::size_t i = 0; i < n; ++i) {
        const Table* t = levels[i] == SimdLevel::Avx512 ? avx512 : levels[i] == SimdLevel::Avx2 ? avx2 : &portable;
        if (t) out[count++] = t;
    }
    return count;
}

}  // namespace windfx
