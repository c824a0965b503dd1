#pragma once
// Gradient noise (Perlin 2002's quintic-faded lattice noise) with its analytic gradient and
// Hessian, three independent channels at once, for curl noise. This is the reference: the
// SIMD kernels (simd_kernels.h) evaluate the same function in float.
//
// n(p) = Σ_corners c  W_c(p) · (g_c · (p − c)),  W_c = w_cx(px) w_cy(py) w_cz(pz),
// with w_1(r) = f(r), w_0(r) = 1 − f(r), f(r) = 6r⁵ − 15r⁴ + 10r³ on the cell-local r ∈ [0,1).
// f', f'' vanish at r = 0 and 1, so n is C² across cells and the curl-noise velocity is C¹.
//   ∂n      = Σ (∂W) a + W g                    (a = g·(p − c) is linear in p)
//   ∂²n     = Σ (∂²W) a + ∂_j W g_k + ∂_k W g_j
//
// Each corner's gradient is one of 16 directions (Perlin's twelve cube edges, four twice),
// picked by 4 bits of an arithmetic hash of the corner and a seed; the three channels take
// three different 4-bit fields of the same hash. No permutation table, so no memory gathers:
// in SIMD the 16 directions sit in a register and a lookup is one permute.
#include <cmath>
#include <cstdint>

namespace windfx {

namespace detail {

/// A 32-bit integer hash with good avalanche (Wellons' "lowbias32").
constexpr std::uint32_t hash32(std::uint32_t x)
{
    x ^= x >> 16;
    x *= 0x7feb352dU;
    x ^= x >> 15;
    x *= 0x846ca68bU;
    x ^= x >> 16;
    return x;
}

// Per-axis multipliers of the lattice hash: a corner's key is the xor of the three products
// and the seed, so a SIMD kernel forms the x part once per cell and gets the +1 corner by an add.
inline constexpr std::uint32_t kLatticeX = 0x8da6b343U, kLatticeY = 0xd8163841U, kLatticeZ = 0xcb1ab31fU;

/// The mixing of a corner's key: lowbias32 without its last shift, whose top bits (the only
/// ones used) are already mixed.
constexpr std::uint32_t mixLatticeKey(std::uint32_t x)
{
    x ^= x >> 16;
    x *= 0x7feb352dU;
    x ^= x >> 15;
    x *= 0x846ca68bU;
    return x;
}

constexpr std::uint32_t hashLattice(std::int32_t ix, std::int32_t iy, std::int32_t iz, std::uint32_t seed)
{
    return mixLatticeKey((static_cast<std::uint32_t>(ix) * kLatticeX) ^ (static_cast<std::uint32_t>(iy) * kLatticeY) ^
                         (static_cast<std::uint32_t>(iz) * kLatticeZ) ^ seed);
}

/// Channel c's gradient index: bits 28−4c to 31−4c of the corner hash.
constexpr unsigned gradientIndex(std::uint32_t hash, int channel) { return (hash >> (28 - 4 * channel)) & 15U; }

}  // namespace detail

/// The 16 lattice gradients by axis, scaled by 1/√2 so that |g|² = 1 (the mean square of the
/// uniform-in-a-cube gradients the noise used to draw, so amplitudes keep their meaning).
inline constexpr float kNoiseGradient[3][16] = {
    {0.70710677f, -0.70710677f, 0.70710677f, -0.70710677f, 0.70710677f, -0.70710677f, 0.70710677f, -0.70710677f, 0.0f,
     0.0f, 0.0f, 0.0f, 0.70710677f, 0.0f, -0.70710677f, 0.0f},
    {0.70710677f, 0.70710677f, -0.70710677f, -0.70710677f, 0.0f, 0.0f, 0.0f, 0.0f, 0.70710677f, -0.70710677f,
     0.70710677f, -0.70710677f, 0.70710677f, -0.70710677f, 0.70710677f, -0.70710677f},
    {0.0f, 0.0f, 0.0f, 0.0f, 0.70710677f, 0.70710677f, -0.70710677f, -0.70710677f, 0.70710677f, 0.70710677f,
     -0.70710677f, -0.70710677f, 0.0f, 0.70710677f, 0.0f, -0.70710677f},
};

/// Value, gradient and Hessian (xx, yy, zz, xy, xz, yz) of one noise channel at p.
template <class T>
struct NoiseJet {
    T value;
    T grad[3];
    T hess[6];
};

/// The three channels at p. With WithHessian = false the Hessians are left zero and not computed.
template <class T, bool WithHessian = true>
inline void gradientNoise3(T px, T py, T pz, std::uint32_t seed, NoiseJet<T> (&n)[3])
{
    const T p[3] = {px, py, pz};
    std::int32_t cell[3];
    T w[3][2], dw[3][2], ddw[3][2], r[3];
    for (int a = 0; a < 3; ++a) {
        const T floored = std::floor(p[a]);
        cell[a] = static_cast<std::int32_t>(floored);
        r[a] = p[a] - floored;
        const T s = r[a];
        const T f = s * s * s * (s * (s * T(6) - T(15)) + T(10));
        const T df = T(30) * s * s * (s - T(1)) * (s - T(1));
        const T ddf = T(60) * s * (s - T(1)) * (T(2) * s - T(1));
        w[a][0] = T(1) - f, dw[a][0] = -df, ddw[a][0] = -ddf;
        w[a][1] = f, dw[a][1] = df, ddw[a][1] = ddf;
    }

    for (NoiseJet<T>& channel : n) channel = NoiseJet<T>{};
    for (int corner = 0; corner < 8; ++corner) {
        const int c[3] = {corner & 1, (corner >> 1) & 1, (corner >> 2) & 1};
        const std::uint32_t h = detail::hashLattice(cell[0] + c[0], cell[1] + c[1], cell[2] + c[2], seed);
        const T wx = w[0][c[0]], wy = w[1][c[1]], wz = w[2][c[2]];
        const T dx = dw[0][c[0]], dy = dw[1][c[1]], dz = dw[2][c[2]];
        const T W = wx * wy * wz;
        const T dW[3] = {dx * wy * wz, wx * dy * wz, wx * wy * dz};
        const T ddW[6] = {ddw[0][c[0]] * wy * wz, wx * ddw[1][c[1]] * wz, wx * wy * ddw[2][c[2]],
                          dx * dy * wz,           dx * wy * dz,           wx * dy * dz};
        for (int channel = 0; channel < 3; ++channel) {
            const unsigned i = detail::gradientIndex(h, channel);
            const T g[3] = {T(kNoiseGradient[0][i]), T(kNoiseGradient[1][i]), T(kNoiseGradient[2][i])};
            const T a = g[0] * (r[0] - T(c[0])) + g[1] * (r[1] - T(c[1])) + g[2] * (r[2] - T(c[2]));
            NoiseJet<T>& m = n[channel];
            m.value += W * a;
            for (int j = 0; j < 3; ++j) m.grad[j] += dW[j] * a + W * g[j];
            if constexpr (WithHessian) {
                for (int j = 0; j < 3; ++j) m.hess[j] += ddW[j] * a + T(2) * dW[j] * g[j];
                m.hess[3] += ddW[3] * a + dW[0] * g[1] + dW[1] * g[0];
                m.hess[4] += ddW[4] * a + dW[0] * g[2] + dW[2] * g[0];
                m.hess[5] += ddW[5] * a + dW[1] * g[2] + dW[2] * g[1];
            }
        }
    }
}

}  // namespace windfx
