#pragma once
// The dust's Brownian kicks (dust_kind.h), explicitly vectorised: three normals per particle by
// Box–Muller in float from four 32-bit random words, either given or drawn by counter_rng.h from
// the particle's id, compiled once per instruction set (core/simd_dispatch.h). Each lane is one
// particle on its own; brownian_kernels_test.cpp checks the normals and the counter words.
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace windfx {

struct BrownianKernels {
    std::string_view name;  // "avx512", "avx2" or "portable"
    /// v += scale · (n₀, n₁, n₂) for every point: three normals by Box–Muller from the point's
    /// four 32-bit random words bits[0..3][i] (their top 23 bits each, as uniforms (2k + 1)/2²⁴;
    /// the normals' tails are cut at 5.8 σ, where the smallest of those puts them).
    void (*gaussianKicks)(const std::uint32_t* const bits[4], std::size_t count, float scale, float* vx, float* vy,
                          float* vz);
    /// gaussianKicks with each point's words drawn by counter_rng.h: the first two draws of
    /// CounterRng(seed, stream, ids[i]), low half first, given keyPrefix =
    /// mix64(mix64(seed + 0x9e3779b97f4a7c15) ^ stream); the same kicks, without the words in memory.
    void (*counterGaussianKicks)(std::uint64_t keyPrefix, const std::int64_t* ids, std::size_t count, float scale,
                                 float* vx, float* vy, float* vz);
};

/// The kernels of the level core/simd_dispatch.h chose for the process.
const BrownianKernels& brownianKernels();

/// Every level's kernels this CPU runs, best first: for tests that compare them.
std::size_t availableBrownianKernels(const BrownianKernels* out[3]);

namespace simd_v4 {
extern const BrownianKernels kBrownianKernels;
}
namespace simd_v3 {
extern const BrownianKernels kBrownianKernels;
}
namespace simd_portable {
extern const BrownianKernels kBrownianKernels;
}

}  // namespace windfx
