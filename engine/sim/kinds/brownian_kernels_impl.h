// The bodies of brownian_kernels.h, compiled once per instruction set by brownian_kernels_v4.cpp, _v3.cpp and
// _portable.cpp, each defining WINDFX_SIMD_NAMESPACE first (core/simd_lanes.h). No includes beyond
// these: an inline function of another header, emitted here with AVX-512 instructions, could be
// the copy the linker keeps for the whole program.
#ifndef WINDFX_SIMD_NAMESPACE
#error "define WINDFX_SIMD_NAMESPACE before including brownian_kernels_impl.h"
#endif

#include "core/simd_lanes.h"
#include "engine/sim/kinds/brownian_kernels.h"

namespace windfx::WINDFX_SIMD_NAMESPACE {

namespace {

/// v += scale · (three normals) for the lanes < n at v + begin, from four words of random bits
/// per lane.
inline void boxMullerKick(const vu bits[4], std::size_t n, float scale, float* vx, float* vy, float* vz)
{
    vf uniform[4];
    for (int k = 0; k < 4; ++k) {
        // (2k + 1) / 2²⁴ for the top 23 bits k: exact in float, in (0, 1), never 0 or 1.
        uniform[k] = __builtin_convertvector((vi)((bits[k] >> 9) * 2u + 1u), vf) * 0x1.0p-24f;
    }
    const vf r1 = sqrtLanes(-2.0f * logPositive(uniform[0]));
    const vf r2 = sqrtLanes(-2.0f * logPositive(uniform[2]));
    vf s1, c1, s2, c2;
    sinCosTurns(uniform[1], s1, c1);
    sinCosTurns(uniform[3], s2, c2);
    storePart(vx, loadPart(vx, n, 0.0f) + scale * (r1 * c1), n);
    storePart(vy, loadPart(vy, n, 0.0f) + scale * (r1 * s1), n);
    storePart(vz, loadPart(vz, n, 0.0f) + scale * (r2 * c2), n);
}

void gaussianKicks(const std::uint32_t* const bits[4], std::size_t count, float scale, float* vx, float* vy, float* vz)
{
    for (std::size_t begin = 0; begin < count; begin += kLanes) {
        const std::size_t n = count - begin < kLanes ? count - begin : kLanes;
        vu b[4];
        for (int k = 0; k < 4; ++k) {
            b[k] = vu{};
            if (n == kLanes) {
                std::memcpy(&b[k], bits[k] + begin, sizeof b[k]);
            } else {
                for (std::size_t i = 0; i < n; ++i) b[k][i] = bits[k][begin + i];
            }
        }
        boxMullerKick(b, n, scale, vx + begin, vy + begin, vz + begin);
    }
}

using vu64 = std::uint64_t __attribute__((vector_size(8 * kLanes)));

/// counter_rng.h's mix64, lane by lane.
inline vu64 mix64Lanes(vu64 z)
{
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

void counterGaussianKicks(std::uint64_t keyPrefix, const std::int64_t* ids, std::size_t count, float scale, float* vx,
                          float* vy, float* vz)
{
    constexpr std::uint64_t kGolden = 0x9e3779b97f4a7c15ULL;
    for (std::size_t begin = 0; begin < count; begin += kLanes) {
        const std::size_t n = count - begin < kLanes ? count - begin : kLanes;
        vu64 id = vu64{};
        if (n == kLanes) {
            std::memcpy(&id, ids + begin, sizeof id);
        } else {
            for (std::size_t i = 0; i < n; ++i) id[i] = static_cast<std::uint64_t>(ids[begin + i]);
        }
        // CounterRng(seed, stream, id): key = mix64(prefix + id); its first two draws.
        const vu64 key = mix64Lanes(id + keyPrefix);
        const vu64 a = mix64Lanes(key + kGolden), b = mix64Lanes(key + 2 * kGolden);
        const vu bits[4] = {__builtin_convertvector(a, vu), __builtin_convertvector(a >> 32, vu),
                            __builtin_convertvector(b, vu), __builtin_convertvector(b >> 32, vu)};
        boxMullerKick(bits, n, scale, vx + begin, vy + begin, vz + begin);
    }
}

}  // namespace

extern const BrownianKernels kBrownianKernels;
const BrownianKernels kBrownianKernels{WINDFX_SIMD_NAME, &gaussianKicks, &counterGaussianKicks};

}  // namespace windfx::WINDFX_SIMD_NAMESPACE
