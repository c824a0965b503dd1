#pragma once
// A vector potential ψ and its first and second derivatives for a block of points, in
// structure-of-arrays form. Every wind primitive adds its ψ into one block; the wind is then
// u = ∇×ψ of the sum (curlOfJet), so it is divergence-free by construction. Keeping ψ itself,
// not only u, is what lets obstacles modulate the summed potential (Bridson et al. 2007).
//
// The velocity Jacobian needs second derivatives of ψ:
//   u_i = ε_ijl ∂_j ψ_l     ⇒     ∂u_i/∂x_k = ε_ijl ∂_j ∂_k ψ_l.
// Each Hessian is stored once per symmetric pair, so the trace of the Jacobian,
//   Σ_i ε_ijl ∂_j ∂_i ψ_l,
// cancels term by term: the analytic divergence is zero up to the rounding of three sums.
#include <cstddef>
#include <cstring>

#include "core/vec3.h"
#include "fields/simd_kernels.h"

namespace windfx {

/// Index of the symmetric second derivative ∂²/∂x_a∂x_b in a 6-entry Hessian.
constexpr int hessianIndex(int a, int b)
{
    constexpr int table[3][3] = {{0, 3, 4}, {3, 1, 5}, {4, 5, 2}};
    return table[a][b];
}

/// How many derivatives of ψ a caller needs: the velocity needs the first, its Jacobian the
/// second. Advection asks only for First, which skips every Hessian (about half the work).
enum class JetOrder { First, Second };

/// Points per block: small enough that a block's jets (30 arrays) stay in L1/L2.
inline constexpr std::size_t kJetBlock = kKernelBlock;

template <class T>
struct PotentialJetBlock {
    T psi[3][kJetBlock];      // ψ_l
    T grad[3][3][kJetBlock];  // grad[l][j] = ∂ψ_l/∂x_j
    T hess[3][6][kJetBlock];  // hess[l][hessianIndex(a,b)] = ∂²ψ_l/∂x_a∂x_b
    std::size_t count = 0;

    /// Zeroes ψ, its gradient and, for JetOrder::Second, its Hessians for n points.
    void clear(std::size_t n, JetOrder order)
    {
        count = n;
        if (n == kJetBlock) {
            // A whole block (the common case): one fill per member rather than one per array.
            std::memset(psi, 0, sizeof psi);
            std::memset(grad, 0, sizeof grad);
            if (order != JetOrder::First) std::memset(hess, 0, sizeof hess);
            return;
        }
        for (auto& c : psi)
            for (std::size_t p = 0; p < n; ++p) c[p] = T(0);
        for (auto& row : grad)
            for (auto& c : row)
                for (std::size_t p = 0; p < n; ++p) c[p] = T(0);
        if (order == JetOrder::First) return;
        for (auto& row : hess)
            for (auto& c : row)
                for (std::size_t p = 0; p < n; ++p) c[p] = T(0);
    }
};

/// Positions of one block (at most kJetBlock points).
template <class T>
struct PositionBlock {
    const T* x;
    const T* y;
    const T* z;
    std::size_t count;
};

/// The float jet's ψ and ∇ψ as the SIMD kernels take them (simd_kernels.h).
inline FirstJetBlockRef firstJetBlock(const PositionBlock<float>& x, PotentialJetBlock<float>& jet)
{
    FirstJetBlockRef block{x.x, x.y, x.z, x.count, {jet.psi[0], jet.psi[1], jet.psi[2]}, {}};
    for (int c = 0; c < 3; ++c)
        for (int j = 0; j < 3; ++j) block.grad[c][j] = jet.grad[c][j];
    return block;
}

/// Writes u = ∇×ψ, and when `jacobian` is non-null (the jet must then be JetOrder::Second) J[3i+k] = ∂u_i/∂x_k, for the block's points.
template <class T>
void curlOfJet(const PotentialJetBlock<T>& jet, Vec3Span<T> u, T* const* jacobian)
{
    const std::size_t n = jet.count;
    for (std::size_t p = 0; p < n; ++p) {
        u.x[p] = jet.grad[2][1][p] - jet.grad[1][2][p];
        u.y[p] = jet.grad[0][2][p] - jet.grad[2][0][p];
        u.z[p] = jet.grad[1][0][p] - jet.grad[0][1][p];
    }
    if (!jacobian) return;
    for (int k = 0; k < 3; ++k) {
        T* j0 = jacobian[0 * 3 + k];
        T* j1 = jacobian[1 * 3 + k];
        T* j2 = jacobian[2 * 3 + k];
        const T* h2y = jet.hess[2][hessianIndex(1, k)];
        const T* h1z = jet.hess[1][hessianIndex(2, k)];
        const T* h0z = jet.hess[0][hessianIndex(2, k)];
        const T* h2x = jet.hess[2][hessianIndex(0, k)];
        const T* h1x = jet.hess[1][hessianIndex(0, k)];
        const T* h0y = jet.hess[0][hessianIndex(1, k)];
        for (std::size_t p = 0; p < n; ++p) {
            j0[p] = h2y[p] - h1z[p];
            j1[p] = h0z[p] - h2x[p];
            j2[p] = h1x[p] - h0y[p];
        }
    }
}

}  // namespace windfx
