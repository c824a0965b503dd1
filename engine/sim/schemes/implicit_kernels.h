#pragma once
// The explicitly vectorised closed form of the implicit solves (implicit_solve.h) for a model
// linear in v (dust's drag): A ← A − (I − c_v ∂a/∂v)⁻¹(A − a) by the cofactor inverse, one point
// per lane, compiled once per instruction set (core/simd_dispatch.h). Paths differ from each other
// only by float rounding (FMA contraction); implicit_kernels_test.cpp states the tolerance.
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace windfx {

struct ImplicitKernels {
    std::string_view name;  // "avx512", "avx2" or "portable"
    /// The closed form of implicit_solve.h for every point i: with J = I − cv[i] M (M_rk = m[3r+k][i],
    /// ∂a/∂v), a ← a − J⁻¹(a − f). Returns how many points' results are not finite.
    std::size_t (*linearImplicitSolve)(const float* const m[9], const float* cv, const float* const f[3],
                                       float* const a[3], std::size_t count);
};

/// The kernels of the level core/simd_dispatch.h chose for the process.
const ImplicitKernels& implicitKernels();

/// Every level's kernels this CPU runs, best first: for tests that compare them.
std::size_t availableImplicitKernels(const ImplicitKernels* out[3]);

namespace simd_v4 {
extern const ImplicitKernels kImplicitKernels;
}
namespace simd_v3 {
extern const ImplicitKernels kImplicitKernels;
}
namespace simd_portable {
extern const ImplicitKernels kImplicitKernels;
}

}  // namespace windfx
