// The bodies of implicit_kernels.h, compiled once per instruction set by implicit_kernels_v4.cpp, _v3.cpp and
// _portable.cpp, each defining WINDFX_SIMD_NAMESPACE first (core/simd_lanes.h). No includes beyond
// these: an inline function of another header, emitted here with AVX-512 instructions, could be
// the copy the linker keeps for the whole program.
#ifndef WINDFX_SIMD_NAMESPACE
#error "define WINDFX_SIMD_NAMESPACE before including implicit_kernels_impl.h"
#endif

#include "core/simd_lanes.h"
#include "engine/sim/schemes/implicit_kernels.h"

namespace windfx::WINDFX_SIMD_NAMESPACE {

namespace {

/// The implicit solves' closed form: J = I − c_v M, A ← A − J⁻¹(A − F), J⁻¹ = adj J / det J by
/// cofactors (J is near the identity for the drags it serves, so no pivoting is needed).
std::size_t linearImplicitSolve(const float* const m[9], const float* cv, const float* const f[3], float* const a[3],
                                std::size_t count)
{
    vi nonFinite = vi{};
    for (std::size_t begin = 0; begin < count; begin += kLanes) {
        const std::size_t n = count - begin < kLanes ? count - begin : kLanes;
        const vf k = loadPart(cv + begin, n, 0.0f);
        vf j[9];
        for (int e = 0; e < 9; ++e) j[e] = (e % 4 == 0 ? 1.0f : 0.0f) - k * loadPart(m[e] + begin, n, 0.0f);
        vf A[3], R[3];
        for (int c = 0; c < 3; ++c) {
            A[c] = loadPart(a[c] + begin, n, 0.0f);
            R[c] = A[c] - loadPart(f[c] + begin, n, 0.0f);
        }
        // C[r][c], the cofactor of J_rc; (J⁻¹R)_r = Σ_c C[c][r] R_c / det.
        const vf C[3][3] = {{j[4] * j[8] - j[5] * j[7], j[5] * j[6] - j[3] * j[8], j[3] * j[7] - j[4] * j[6]},
                            {j[2] * j[7] - j[1] * j[8], j[0] * j[8] - j[2] * j[6], j[1] * j[6] - j[0] * j[7]},
                            {j[1] * j[5] - j[2] * j[4], j[2] * j[3] - j[0] * j[5], j[0] * j[4] - j[1] * j[3]}};
        const vf inverseDet = 1.0f / (j[0] * C[0][0] + j[1] * C[0][1] + j[2] * C[0][2]);
        for (int r = 0; r < 3; ++r) {
            A[r] -= (C[0][r] * R[0] + C[1][r] * R[1] + C[2][r] * R[2]) * inverseDet;
            storePart(a[r] + begin, A[r], n);
        }
        const vf sum = A[0] + A[1] + A[2];
        nonFinite -= sum - sum != 0.0f;  // a lane's mask is −1 where its sum is NaN or infinite
    }
    std::size_t total = 0;
    for (std::size_t i = 0; i < kLanes; ++i) total += static_cast<std::size_t>(nonFinite[i]);
    return total;
}

}  // namespace

extern const ImplicitKernels kImplicitKernels;
const ImplicitKernels kImplicitKernels{WINDFX_SIMD_NAME, &linearImplicitSolve};

}  // namespace windfx::WINDFX_SIMD_NAMESPACE
