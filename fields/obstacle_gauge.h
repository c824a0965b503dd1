#pragma once
// Re-centring the uniform flow's potential on each obstacle.
//
// ψ_U = ½ U × (x − o) gives the same free wind for any o, but the obstacles multiply the summed
// potential by A, and the masked wind A U + ∇A × ½ U × (x − o) depends on o: an obstacle far
// from o gets a strong spurious circulation. With o at the obstacle's centre, the same term is
// the flow round it (for a sphere it is close to potential flow). Several obstacles cannot share
// one o, so we subtract a gauge field G = ∇φ,
//   φ(x) = Σ_i w_i(x) K_i·x,   K_i = ½ U × (g_i − o),
// where w_i = 1 within obstacle i's reach (its bounding radius plus its influence) and falls to
// 0 beyond it (a septic smoothstep in r², C³). Near obstacle i, G = K_i and ψ_U − G = ½ U × (x −
// g_i): centred. G is a gradient, so ∇×G = 0 identically and the free wind is exactly unchanged;
// the third derivatives of φ fill the Hessians symmetrically in all three indices, so that
// cancellation is exact in floating point too. Where obstacles' reaches overlap the K_i add up —
// still a valid potential, just less well centred.
//
// g_i is the obstacle's centre. With a ground plane, o is on the ground, and an obstacle whose
// ramp zone meets the ground's has g_i at ground height too, so a building standing on the
// ground keeps the ground's boundary layer at its foot (the flow then speeds up over its roof).
#include <vector>

#include "fields/obstacles.h"

namespace windfx {

struct GaugeCentre {
    Vec3d centre;  // g_i, m
    double inner;  // w = 1 for r ≤ inner, m
    double outer;  // w = 0 for r ≥ outer, m
};

/// One gauge centre per obstacle that has a centre (spheres, boxes, level sets).
std::vector<GaugeCentre> gaugeCentres(const std::vector<Obstacle>& obstacles, bool hasGround, double groundHeight,
                                      double groundInfluence);

/// jet ← jet − (G, ∂G, ∂²G) with G = ∇φ for the uniform wind U and origin o.
template <class T>
void subtractGauge(PotentialJetBlock<T>& jet, const PositionBlock<T>& x, const std::vector<GaugeCentre>& centres,
                   const Vec3d& U, const Vec3d& origin, JetOrder order)
{
    for (const GaugeCentre& g : centres) {
        const Vec3d K = 0.5 * cross(U, g.centre - origin);
        const T k[3] = {T(K.x), T(K.y), T(K.z)};
        const T s0 = T(g.inner * g.inner), s1 = T(g.outer * g.outer), inv = T(1) / (s1 - s0);
        for (std::size_t p = 0; p < x.count; ++p) {
            const T y[3] = {x.x[p] - T(g.centre.x), x.y[p] - T(g.centre.y), x.z[p] - T(g.centre.z)};
            const T s = y[0] * y[0] + y[1] * y[1] + y[2] * y[2];
            const T t = (s - s0) * inv;
            // w(s) = 1 − S(t), S(t) = 35t⁴ − 84t⁵ + 70t⁶ − 20t⁷ (C³ at both ends).
            T w = T(1), w1 = T(0), w2 = T(0), w3 = T(0);
            if (t >= T(1)) continue;  // beyond the reach: w = 0
            if (t > T(0)) {
                const T t2 = t * t, t3 = t2 * t, u = T(1) - t;
                w = T(1) - t2 * t2 * (T(35) - t * (T(84) - t * (T(70) - T(20) * t)));
                w1 = -T(140) * t3 * u * u * u * inv;
                w2 = -T(420) * t2 * u * u * (T(1) - T(2) * t) * inv * inv;
                w3 = -T(840) * t * u * (T(1) - T(5) * t + T(5) * t2) * inv * inv * inv;
            }
            // φ = w(s) L, L = K·x. With ∂s = 2y, ∂²s = 2I:
            //  ∂_a w = 2w' y_a,  ∂_ab w = 4w'' y_a y_b + 2w' δ_ab,
            //  ∂_abc w = 8w''' y_a y_b y_c + 4w'' (δ_ab y_c + δ_ac y_b + δ_bc y_a).
            const T L = k[0] * x.x[p] + k[1] * x.y[p] + k[2] * x.z[p];
            T dw[3], ddw[3][3];
            for (int a = 0; a < 3; ++a) dw[a] = T(2) * w1 * y[a];
            for (int a = 0; a < 3; ++a)
                for (int b = a; b < 3; ++b)
                    ddw[a][b] = ddw[b][a] = T(4) * w2 * y[a] * y[b] + (a == b ? T(2) * w1 : T(0));
            // G_l = ∂_l φ = ∂_l w L + w K_l
            for (int l = 0; l < 3; ++l) jet.psi[l][p] -= dw[l] * L + w * k[l];
            // ∂_j G_l = ∂_jl w L + ∂_l w K_j + ∂_j w K_l, computed once per unordered pair so the
            // curl of G cancels exactly.
            for (int j = 0; j < 3; ++j)
                for (int l = j; l < 3; ++l) {
                    const T value = ddw[j][l] * L + dw[l] * k[j] + dw[j] * k[l];
                    jet.grad[l][j][p] -= value;
                    if (l != j) jet.grad[j][l][p] -= value;
                }
            if (order == JetOrder::Second) {
                // ∂_jk G_l = ∂_jkl w L + ∂_jk w K_l + ∂_jl w K_k + ∂_kl w K_j, symmetric in j, k, l:
                // computed once per sorted triple and written to all its permutations.
                T third[3][3][3];
                for (int a = 0; a < 3; ++a)
                    for (int b = a; b < 3; ++b)
                        for (int c = b; c < 3; ++c) {
                            const T dddw =
                                T(8) * w3 * y[a] * y[b] * y[c] +
                                T(4) * w2 * ((a == b ? y[c] : T(0)) + (a == c ? y[b] : T(0)) + (b == c ? y[a] : T(0)));
                            const T value = dddw * L + ddw[a][b] * k[c] + ddw[a][c] * k[b] + ddw[b][c] * k[a];
                            third[a][b][c] = third[a][c][b] = third[b][a][c] = value;
                            third[b][c][a] = third[c][a][b] = third[c][b][a] = value;
                        }
                for (int j = 0; j < 3; ++j)
                    for (int kk = j; kk < 3; ++kk)
                        for (int l = 0; l < 3; ++l) jet.hess[l][hessianIndex(j, kk)][p] -= third[j][kk][l];
            }
        }
    }
}

}  // namespace windfx
