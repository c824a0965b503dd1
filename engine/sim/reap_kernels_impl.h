// The bodies of reap_kernels.h, compiled once per instruction set by reap_kernels_v4.cpp, _v3.cpp and
// _portable.cpp, each defining WINDFX_SIMD_NAMESPACE first (core/simd_lanes.h). No includes beyond
// these: an inline function of another header, emitted here with AVX-512 instructions, could be
// the copy the linker keeps for the whole program.
#ifndef WINDFX_SIMD_NAMESPACE
#error "define WINDFX_SIMD_NAMESPACE before including reap_kernels_impl.h"
#endif

#include "core/simd_lanes.h"
#include "engine/sim/reap_kernels.h"

namespace windfx::WINDFX_SIMD_NAMESPACE {

namespace {

void deathMarks(const DeathMarkInput& in, std::size_t first, std::size_t end, std::uint8_t* dead,
                std::uint64_t counts[5])
{
    using vbyte = std::uint8_t __attribute__((vector_size(kLanes)));
    vi lane;
    for (std::size_t i = 0; i < kLanes; ++i) lane[i] = static_cast<std::int32_t>(i);
    vi tally[4] = {vi{}, vi{}, vi{}, vi{}};  // per lane: −(how many marked 1 … 4)
    for (std::size_t begin = first; begin < end; begin += kLanes) {
        const std::size_t n = end - begin < kLanes ? end - begin : kLanes;
        vf p[3], sum = vf{};
        for (int a = 0; a < 3; ++a) {
            p[a] = loadPart(in.p[a] + begin, n, 0.0f);
            sum += p[a] + loadPart(in.v[a] + begin, n, 0.0f);
        }
        const vi infinite = ~(vi)(sum - sum == 0.0f);  // s − s is 0 for a finite sum, NaN otherwise
        vi inside = vi{} - 1;
        for (int a = 0; a < 3; ++a) inside &= (vi)(p[a] >= in.lo[a]) & (vi)(p[a] <= in.hi[a]);
        const vi away = in.bounded ? ~inside : vi{};
        const vi old = (vi)(loadPart(in.age + begin, n, 0.0f) >= loadPart(in.life + begin, n, 1.0f));
        vbyte hit = vbyte{};
        if (n == kLanes) {
            std::memcpy(&hit, in.killed + begin, sizeof hit);
        } else {
            for (std::size_t i = 0; i < n; ++i) hit[i] = in.killed[begin + i];
        }
        const vi killed = __builtin_convertvector(hit, vi) != 0;
        vi cause = old & 1;
        cause = away ? vi{} + 2 : cause;
        cause = infinite ? vi{} + 3 : cause;
        cause = killed ? vi{} + 4 : cause;
        cause = lane < static_cast<std::int32_t>(n) ? cause : vi{};
        for (int c = 0; c < 4; ++c) tally[c] += cause == c + 1;
        const vbyte bytes = __builtin_convertvector(cause, vbyte);
        std::memcpy(dead + begin, &bytes, n);
    }
    for (int c = 0; c < 4; ++c)
        for (std::size_t i = 0; i < kLanes; ++i) counts[c + 1] += static_cast<std::uint64_t>(-tally[c][i]);
}

}  // namespace

extern const ReapKernels kReapKernels;
const ReapKernels kReapKernels{WINDFX_SIMD_NAME, &deathMarks};

}  // namespace windfx::WINDFX_SIMD_NAMESPACE
