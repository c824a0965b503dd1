#pragma once
// The counter hashes behind ParticleAppearance's block lookups, explicitly compiled once per
// instruction set (core/simd_dispatch.h): AVX-512 multiplies eight 64-bit words at once, where
// one particle's two SplitMix64 finalisers are the whole cost of finding its pscale or colour.
// Integer arithmetic only, so every level gives the same bits (particle_appearance_test.cpp).
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace windfx {

struct AppearanceKernels {
    std::string_view name;  // "avx512", "avx2" or "portable"
    /// bits[t] = mix64(mix64(keys[t]) + steps[t]) >> 11 for t < n (counter_rng.h: the 53 bits of
    /// uniformAt for the particle key mix64(keys[t]) and the draw step steps[t]).
    void (*drawBits)(const std::uint64_t* keys, const std::uint64_t* steps, std::size_t n, std::uint64_t* bits);
};

/// The kernels of the level core/simd_dispatch.h chose for the process.
const AppearanceKernels& appearanceKernels();

/// Every level's kernels this CPU runs, best first: for tests that compare them.
std::size_t availableAppearanceKernels(const AppearanceKernels* out[3]);

namespace simd_v4 {
extern const AppearanceKernels kAppearanceKernels;
}
namespace simd_v3 {
extern const AppearanceKernels kAppearanceKernels;
}
namespace simd_portable {
extern const AppearanceKernels kAppearanceKernels;
}

}  // namespace windfx
