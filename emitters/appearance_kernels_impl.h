// The bodies of appearance_kernels.h, compiled once per instruction set by appearance_kernels_v4.cpp,
// _v3.cpp and _portable.cpp, each defining WINDFX_SIMD_NAMESPACE and WINDFX_SIMD_NAME first. No
// includes beyond these: an inline function of another header, emitted here with AVX-512
// instructions, could be the copy the linker keeps for the whole program. A plain loop the
// compiler vectorises (vpmullq at x86-64-v4).
#ifndef WINDFX_SIMD_NAMESPACE
#error "define WINDFX_SIMD_NAMESPACE before including appearance_kernels_impl.h"
#endif

#include "emitters/appearance_kernels.h"

namespace windfx::WINDFX_SIMD_NAMESPACE {

namespace {

// counter_rng.h's mix64, restated here (see above).
inline std::uint64_t finalise(std::uint64_t z)
{
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

void drawBits(const std::uint64_t* keys, const std::uint64_t* steps, std::size_t n, std::uint64_t* bits)
{
    for (std::size_t t = 0; t < n; ++t) bits[t] = finalise(finalise(keys[t]) + steps[t]) >> 11;
}

}  // namespace

const AppearanceKernels kAppearanceKernels{WINDFX_SIMD_NAME, &drawBits};

}  // namespace windfx::WINDFX_SIMD_NAMESPACE
