#pragma once
// A smooth scalar field m(x) with its gradient and Hessian for a block of points, and the
// product rule that multiplies a potential jet by it. Every way windfx bends the wind without
// breaking incompressibility goes through here: ψ' = m ψ is still a vector potential, so
// u' = ∇×(mψ) = m u + ∇m × ψ is still exactly divergence-free. Masks (bounded fields, curl-noise
// modulation) and obstacles (Bridson's distance ramp) are all such scalars.
//
//   ∂_j(m ψ_l)       = m ∂_jψ_l + ∂_j m ψ_l
//   ∂_j∂_k(m ψ_l)    = m ∂_j∂_kψ_l + ∂_j m ∂_kψ_l + ∂_k m ∂_jψ_l + ∂_j∂_k m ψ_l
#include <cstddef>

#include "fields/potential_jet.h"

namespace windfx {

template <class T>
struct ScalarJetBlock {
    T value[kJetBlock];
    T grad[3][kJetBlock];
    T hess[6][kJetBlock];  // hessianIndex(a, b)

    /// m = 1 with zero derivatives for the first n points.
    void setOne(std::size_t n)
    {
        for (std::size_t p = 0; p < n; ++p) value[p] = T(1);
        for (auto& c : grad)
            for (std::size_t p = 0; p < n; ++p) c[p] = T(0);
        for (auto& c : hess)
            for (std::size_t p = 0; p < n; ++p) c[p] = T(0);
    }
};

/// ψ ← m ψ for the jet's points, to the jet's order.
template <class T>
void multiplyJet(PotentialJetBlock<T>& jet, const ScalarJetBlock<T>& m, JetOrder order)
{
    const std::size_t n = jet.count;
    for (int l = 0; l < 3; ++l) {
        if (order == JetOrder::Second) {
            for (int a = 0; a < 3; ++a) {
                for (int b = a; b < 3; ++b) {
                    T* h = jet.hess[l][hessianIndex(a, b)];
                    const T* ma = m.grad[a];
                    const T* mb = m.grad[b];
                    const T* mab = m.hess[hessianIndex(a, b)];
                    const T* ga = jet.grad[l][a];
                    const T* gb = jet.grad[l][b];
                    const T* psi = jet.psi[l];
                    for (std::size_t p = 0; p < n; ++p) {
                        h[p] = m.value[p] * h[p] + ma[p] * gb[p] + mb[p] * ga[p] + mab[p] * psi[p];
                    }
                }
            }
        }
        for (int j = 0; j < 3; ++j) {
            T* g = jet.grad[l][j];
            for (std::size_t p = 0; p < n; ++p) g[p] = m.value[p] * g[p] + m.grad[j][p] * jet.psi[l][p];
        }
        for (std::size_t p = 0; p < n; ++p) jet.psi[l][p] *= m.value[p];
    }
}

/// sum += w · term, to the order given.
template <class T>
void addScaledJet(PotentialJetBlock<T>& sum, const PotentialJetBlock<T>& term, T w, JetOrder order)
{
    const std::size_t n = sum.count;
    for (int l = 0; l < 3; ++l) {
        for (std::size_t p = 0; p < n; ++p) sum.psi[l][p] += w * term.psi[l][p];
        for (int j = 0; j < 3; ++j)
            for (std::size_t p = 0; p < n; ++p) sum.grad[l][j][p] += w * term.grad[l][j][p];
        if (order == JetOrder::Second) {
            for (int s = 0; s < 6; ++s)
                for (std::size_t p = 0; p < n; ++p) sum.hess[l][s][p] += w * term.hess[l][s][p];
        }
    }
}

}  // namespace windfx
