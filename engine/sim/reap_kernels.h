#pragma once
// Reaping's mark of each particle's cause of death (simulation.h's reap stage), explicitly
// vectorised: age reached life, outside the domain, non-finite, killed by a collision, counted per
// cause, compiled once per instruction set (core/simd_dispatch.h). Each lane is one particle on its
// own, so the marks are the same on every path (reap_kernels_test.cpp).
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace windfx {

/// The columns and bounds deathMarks reads: positions, velocities, age and life (s), the
/// collision kills (non-zero: killed), and the domain box, which only kills when `bounded`.
struct DeathMarkInput {
    const float* p[3];
    const float* v[3];
    const float* age;
    const float* life;
    const std::uint8_t* killed;
    float lo[3], hi[3];
    bool bounded;
};

struct ReapKernels {
    std::string_view name;  // "avx512", "avx2" or "portable"
    /// For the particles i of [begin, end): dead[i] = why particle i dies: 0 it lives, 1 age ≥ life,
    /// 2 outside the box (bounded only), 3 a non-finite position or velocity, 4 killed; the largest
    /// that applies. counts[c] += the number marked c, for c = 1 … 4 (counts[0] is left alone).
    void (*deathMarks)(const DeathMarkInput& in, std::size_t begin, std::size_t end, std::uint8_t* dead,
                       std::uint64_t counts[5]);
};

/// The kernels of the level core/simd_dispatch.h chose for the process.
const ReapKernels& reapKernels();

/// Every level's kernels this CPU runs, best first: for tests that compare them.
std::size_t availableReapKernels(const ReapKernels* out[3]);

namespace simd_v4 {
extern const ReapKernels kReapKernels;
}
namespace simd_v3 {
extern const ReapKernels kReapKernels;
}
namespace simd_portable {
extern const ReapKernels kReapKernels;
}

}  // namespace windfx
