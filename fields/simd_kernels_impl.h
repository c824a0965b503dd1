// The bodies of the SIMD kernels (simd_kernels.h), written once with GCC's vector extensions
// and compiled once per instruction set, a vector being one native register: 16 lanes with
// AVX-512, 8 with AVX2, 4 with the baseline. Only the gradient lookup is written per
// instruction set. Included by exactly one .cpp per path, which defines WINDFX_SIMD_NAMESPACE
// first. Everything here has internal linkage or lives in that namespace, so code built for
// one instruction set never stands in for another's.
//
// No includes beyond these: an inline function of another header, emitted here with AVX-512
// instructions, could be the copy the linker keeps for the whole program.
#ifndef WINDFX_SIMD_NAMESPACE
#error "define WINDFX_SIMD_NAMESPACE before including simd_kernels_impl.h"
#endif

#include <cstddef>
#include <cstdint>
#include <cstring>

#if defined(__AVX2__) || defined(__AVX512F__)
// GCC 12 warns falsely inside avx512fintrin.h (its own _mm512_undefined_ps pass-through).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <immintrin.h>
#pragma GCC diagnostic pop
#endif

#include "fields/gradient_noise.h"  // only its constants: the lattice multipliers and gradients
#include "fields/simd_kernels.h"

namespace windfx::WINDFX_SIMD_NAMESPACE {

namespace {

// One native register per vector: 16 lanes with AVX-512, 8 with AVX2, 4 with the baseline.
#if defined(__AVX512F__)
constexpr std::size_t kLanes = 16;
#elif defined(__AVX2__)
constexpr std::size_t kLanes = 8;
#else
constexpr std::size_t kLanes = 4;
#endif
using vf = float __attribute__((vector_size(4 * kLanes)));
using vi = std::int32_t __attribute__((vector_size(4 * kLanes)));
using vu = std::uint32_t __attribute__((vector_size(4 * kLanes)));

inline vf load(const float* p)
{
    vf v;
    std::memcpy(&v, p, sizeof v);
    return v;
}

inline void store(float* p, vf v) { std::memcpy(p, &v, sizeof v); }

inline vi floorToInt(vf x)
{
    const vi truncated = __builtin_convertvector(x, vi);
    return truncated + (vi)(__builtin_convertvector(truncated, vf) > x);  // −1 where truncation rounded up
}

/// One axis of the 16 gradients, held in registers: a lookup is a permute, never a gather.
struct GradientAxis {
#if defined(__AVX512F__)
    vf table;
    explicit GradientAxis(const float* g) : table(load(g)) {}
    vf operator[](vi index) const { return (vf)_mm512_permutexvar_ps((__m512i)index, (__m512)table); }
#elif defined(__AVX2__)
    vf low, high;
    explicit GradientAxis(const float* g) : low(load(g)), high(load(g + 8)) {}
    vf operator[](vi index) const
    {
        // vpermps reads the index's low 3 bits; bit 3, shifted into the sign, picks the half.
        return (vf)_mm256_blendv_ps(_mm256_permutevar8x32_ps((__m256)low, (__m256i)index),
                                    _mm256_permutevar8x32_ps((__m256)high, (__m256i)index),
                                    _mm256_castsi256_ps(_mm256_slli_epi32((__m256i)index, 28)));
    }
#else
    float table[16];
    explicit GradientAxis(const float* g) { std::memcpy(table, g, sizeof table); }
    vf operator[](vi index) const
    {
        vf out;
        for (std::size_t i = 0; i < kLanes; ++i) out[i] = table[index[i] & 15];
        return out;
    }
#endif
};

/// The quintic fade f(r) = 6r⁵ − 15r⁴ + 10r³ and its derivative 30r²(r − 1)².
inline void fade(vf r, vf& f, vf& df)
{
    const vf r2 = r * r;
    f = r2 * r * (r * (r * 6.0f - 15.0f) + 10.0f);
    const vf s = r - 1.0f;
    df = 30.0f * r2 * (s * s);
}

inline vu mixLatticeKey(vu x)
{
    x ^= x >> 16;
    x *= 0x7feb352dU;
    x ^= x >> 15;
    x *= 0x846ca68bU;
    return x;
}

/// One octave of the three channels, value and gradient, at 16 points (gradient_noise.h).
inline void noiseOctave(vf px, vf py, vf pz, std::uint32_t seed, const GradientAxis gradient[3], vf value[3],
                        vf grad[3][3])
{
    const vi ix = floorToInt(px), iy = floorToInt(py), iz = floorToInt(pz);
    const vf r[3] = {px - __builtin_convertvector(ix, vf), py - __builtin_convertvector(iy, vf),
                     pz - __builtin_convertvector(iz, vf)};
    vf rr[3][2], w[3][2], dw[3][2];  // per axis, for the corner at +0 and at +1
    for (int a = 0; a < 3; ++a) {
        rr[a][0] = r[a];
        rr[a][1] = r[a] - 1.0f;
        vf f, df;
        fade(r[a], f, df);
        w[a][0] = 1.0f - f, w[a][1] = f;
        dw[a][0] = -df, dw[a][1] = df;
    }
    // A corner's key is (ix + cx)·X ^ (iy + cy)·Y ^ (iz + cz)·Z ^ seed, and (i + 1)·M = i·M + M.
    const vu hx0 = ((vu)ix * detail::kLatticeX) ^ seed, hx1 = (((vu)ix * detail::kLatticeX) + detail::kLatticeX) ^ seed;
    const vu hy[2] = {(vu)iy * detail::kLatticeY, (vu)iy * detail::kLatticeY + detail::kLatticeY};
    const vu hz[2] = {(vu)iz * detail::kLatticeZ, (vu)iz * detail::kLatticeZ + detail::kLatticeZ};
    const vu hx[2] = {hx0, hx1};
    for (int c = 0; c < 3; ++c) {
        value[c] = vf{};
        for (int j = 0; j < 3; ++j) grad[c][j] = vf{};
    }
#pragma GCC unroll 2
    for (int cz = 0; cz < 2; ++cz) {
#pragma GCC unroll 2
        for (int cy = 0; cy < 2; ++cy) {
            const vu hyz = hy[cy] ^ hz[cz];
            const vf wyz = w[1][cy] * w[2][cz], dwyWz = dw[1][cy] * w[2][cz], wyDwz = w[1][cy] * dw[2][cz];
#pragma GCC unroll 2
            for (int cx = 0; cx < 2; ++cx) {
                const vu h = mixLatticeKey(hx[cx] ^ hyz);
                const vf W = w[0][cx] * wyz;
                const vf dW[3] = {dw[0][cx] * wyz, w[0][cx] * dwyWz, w[0][cx] * wyDwz};
#pragma GCC unroll 3
                for (int c = 0; c < 3; ++c) {
                    const vi index = (vi)(h >> (28 - 4 * c));
                    const vf g[3] = {gradient[0][index], gradient[1][index], gradient[2][index]};
                    const vf a = g[0] * rr[0][cx] + g[1] * rr[1][cy] + g[2] * rr[2][cz];
                    value[c] += W * a;
                    for (int j = 0; j < 3; ++j) {  // two statements: two FMAs, no add
                        grad[c][j] += dW[j] * a;
                        grad[c][j] += W * g[j];
                    }
                }
            }
        }
    }
}

/// eˣ to about 2 ulp (Cephes' expf: e^x = 2ⁿ e^r, |r| ≤ ln 2 / 2, a degree-5 polynomial);
/// 0 below −87 (where float underflows), for the vortices' axial fade.
inline vf expNegative(vf x)
{
    const vf clamped = x < -87.0f ? vf{} - 87.0f : x;
    const vf n = __builtin_convertvector(floorToInt(clamped * 1.44269504088896341f + 0.5f), vf);
    const vf r = (clamped - n * 0.693359375f) + n * 2.12194440e-4f;  // ln 2 in two parts, exactly
    vf p = vf{} + 1.9875691500e-4f;
    p = p * r + 1.3981999507e-3f;
    p = p * r + 8.3334519073e-3f;
    p = p * r + 4.1665795894e-2f;
    p = p * r + 1.6666665459e-1f;
    p = p * r + 5.0000001201e-1f;
    const vf e = (p * r) * r + r + 1.0f;
    const vi scale = (__builtin_convertvector(n, vi) + 127) << 23;  // 2ⁿ, n ≥ −126 here
    return x < -87.0f ? vf{} : e * (vf)scale;
}

/// ln x for x > 0 (normal floats) to about 2 ulp (Cephes' logf: x = 2ᵉ m, m ∈ [√½, √2)).
inline vf logPositive(vf x)
{
    const vi bits = (vi)x;
    vi e = ((bits >> 23) & 0xff) - 126;
    vf m = (vf)((bits & 0x007fffff) | 0x3f000000);  // in [½, 1)
    const vi small = m < 0.707106781186547524f;
    e += small;                      // −1 where m is below √½
    m = (small ? m + m : m) - 1.0f;  // 2m − 1 or m − 1, in [√½ − 1, √2 − 1)
    const vf z = m * m;
    vf p = vf{} + 7.0376836292e-2f;
    p = p * m - 1.1514610310e-1f;
    p = p * m + 1.1676998740e-1f;
    p = p * m - 1.2420140846e-1f;
    p = p * m + 1.4249322787e-1f;
    p = p * m - 1.6668057665e-1f;
    p = p * m + 2.0000714765e-1f;
    p = p * m - 2.4999993993e-1f;
    p = p * m + 3.3333331174e-1f;
    const vf ef = __builtin_convertvector(e, vf);
    vf y = p * m * z + ef * -2.12194440e-4f - 0.5f * z;
    return (m + y) + ef * 0.693359375f;
}

/// The line vortex's ψ = a Φ g and ∇ψ = a ∇(Φ g) (axisymmetric_potential.h with w = ρ²).
void lineVortexFirst(const LineVortexKernel& v, const FirstJetBlockRef& block)
{
    const float a[3] = {v.axis[0], v.axis[1], v.axis[2]};
    for (std::size_t begin = 0; begin < block.count; begin += kLanes) {
        const std::size_t n = block.count - begin < kLanes ? block.count - begin : kLanes;
        vf y[3];
        const float* source[3] = {block.x, block.y, block.z};
        for (int j = 0; j < 3; ++j) {
            vf p = vf{} + source[j][begin];
            for (std::size_t i = 0; i < n; ++i) p[i] = source[j][begin + i];
            y[j] = p - v.center[j];
        }
        const vf s = a[0] * y[0] + a[1] * y[1] + a[2] * y[2];
        const vf perp[3] = {y[0] - s * a[0], y[1] - s * a[1], y[2] - s * a[2]};
        const vf w = perp[0] * perp[0] + perp[1] * perp[1] + perp[2] * perp[2];
        const vf q = v.coreRadius2 + w;
        const vf phi = -v.k * logPositive(q);
        const vf phiW = -v.k / q;
        const vf g = v.invLength2 == 0.0f ? vf{} + 1.0f : expNegative(-(s * s) * v.invLength2);
        const vf gs = -2.0f * s * v.invLength2 * g;
        const vf F = phi * g, Fw = phiW * g, Fs = phi * gs;
        for (int l = 0; l < 3; ++l) {
            const vf psi = a[l] * F;
            for (std::size_t i = 0; i < n; ++i) block.psi[l][begin + i] += psi[i];
            for (int j = 0; j < 3; ++j) {
                const vf dF = Fw * (2.0f * perp[j]) + Fs * a[j];
                const vf grad = a[l] * dF;
                for (std::size_t i = 0; i < n; ++i) block.grad[l][j][begin + i] += grad[i];
            }
        }
    }
}

void curlNoiseFirst(const NoiseOctaveKernel* octaves, int octaveCount, const float offset[3],
                    const FirstJetBlockRef& block)
{
    // The block padded to whole vectors (with copies of its last point), and its sums kept
    // here until the end: the inner loop has no tail and no scattered accumulators.
    constexpr std::size_t kMax = 64;  // kJetBlock
    const std::size_t count = block.count;
    const std::size_t padded = (count + kLanes - 1) / kLanes * kLanes;
    alignas(64) float position[3][kMax];
    alignas(64) float sums[12][kMax] = {};
    for (std::size_t p = 0; p < padded; ++p) {
        const std::size_t q = p < count ? p : count - 1;
        position[0][p] = block.x[q] - offset[0];
        position[1][p] = block.y[q] - offset[1];
        position[2][p] = block.z[q] - offset[2];
    }
    const GradientAxis gradient[3] = {GradientAxis(kNoiseGradient[0]), GradientAxis(kNoiseGradient[1]),
                                      GradientAxis(kNoiseGradient[2])};
    for (int o = 0; o < octaveCount; ++o) {
        const NoiseOctaveKernel& k = octaves[o];
        for (std::size_t begin = 0; begin < padded; begin += kLanes) {
            vf value[3], grad[3][3];
            noiseOctave(k.frequency[0] * load(position[0] + begin), k.frequency[1] * load(position[1] + begin),
                        k.frequency[2] * load(position[2] + begin), k.seed, gradient, value, grad);
            for (int c = 0; c < 3; ++c) {
                store(sums[c] + begin, load(sums[c] + begin) + k.psiScale * value[c]);
                for (int j = 0; j < 3; ++j) {
                    float* s = sums[3 + 3 * c + j] + begin;
                    store(s, load(s) + k.gradScale[j] * grad[c][j]);
                }
            }
        }
    }
    for (int c = 0; c < 3; ++c) {
        for (std::size_t p = 0; p < count; ++p) block.psi[c][p] += sums[c][p];
        for (int j = 0; j < 3; ++j)
            for (std::size_t p = 0; p < count; ++p) block.grad[c][j][p] += sums[3 + 3 * c + j][p];
    }
}

}  // namespace

extern const SimdKernels kKernels;
const SimdKernels kKernels{WINDFX_SIMD_NAME, &curlNoiseFirst, &lineVortexFirst};

}  // namespace windfx::WINDFX_SIMD_NAMESPACE
