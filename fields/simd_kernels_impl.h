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

/// A lattice corner's contribution to one channel: a = g · (r − corner) and g itself.
struct NoiseCorner {
    vf a, g[3];
};

/// Two corners along x blended by the fade fx: the value, its x-difference a₁ − a₀ (for ∂x) and
/// the blended gradient. Blending by nested lerps, x then y then z, rather than summing eight
/// weighted corners, turns half the multiply-adds into plain subtractions, which run on the
/// adder pipes next to the FMA ones.
struct NoiseLerpX {
    vf A, Dx, G[3];
};

struct NoiseLerpY {
    vf A, Dx, Dy, G[3];
};

inline NoiseCorner noiseCorner(const GradientAxis gradient[3], vu hash, int channel, vf rx, vf ry, vf rz)
{
    const vi index = (vi)(hash >> (28 - 4 * channel));
    NoiseCorner k{vf{}, {gradient[0][index], gradient[1][index], gradient[2][index]}};
    k.a = k.g[0] * rx + k.g[1] * ry + k.g[2] * rz;
    return k;
}

inline vf lerp(vf a, vf b, vf t) { return a + t * (b - a); }

inline NoiseLerpX lerpX(const NoiseCorner& c0, const NoiseCorner& c1, vf fx)
{
    NoiseLerpX p;
    p.Dx = c1.a - c0.a;
    p.A = c0.a + fx * p.Dx;
    for (int j = 0; j < 3; ++j) p.G[j] = lerp(c0.g[j], c1.g[j], fx);
    return p;
}

inline NoiseLerpY lerpY(const NoiseLerpX& p0, const NoiseLerpX& p1, vf fy)
{
    NoiseLerpY q;
    q.Dy = p1.A - p0.A;
    q.A = p0.A + fy * q.Dy;
    q.Dx = lerp(p0.Dx, p1.Dx, fy);
    for (int j = 0; j < 3; ++j) q.G[j] = lerp(p0.G[j], p1.G[j], fy);
    return q;
}

/// One octave of the three channels, value and gradient, at 16 points (gradient_noise.h):
///   n = Σ_k W_k a_k,  ∂_j n = Σ_k ∂_j W_k a_k + Σ_k W_k g_kj,  W_k = Π_axes (1 − f or f),
/// and Σ_k ∂_x W_k a_k = f'(r_x) · (the y–z blend of a₁ − a₀), likewise for y and z.
inline void noiseOctave(vf px, vf py, vf pz, std::uint32_t seed, const GradientAxis gradient[3], vf value[3],
                        vf grad[3][3])
{
    const vi ix = floorToInt(px), iy = floorToInt(py), iz = floorToInt(pz);
    const vf r[3] = {px - __builtin_convertvector(ix, vf), py - __builtin_convertvector(iy, vf),
                     pz - __builtin_convertvector(iz, vf)};
    vf f[3], df[3], r1[3];
    for (int a = 0; a < 3; ++a) {
        fade(r[a], f[a], df[a]);
        r1[a] = r[a] - 1.0f;
    }
    // A corner's key is (ix + cx)·X ^ (iy + cy)·Y ^ (iz + cz)·Z ^ seed, and (i + 1)·M = i·M + M.
    const vu hx0 = ((vu)ix * detail::kLatticeX) ^ seed, hx1 = (((vu)ix * detail::kLatticeX) + detail::kLatticeX) ^ seed;
    const vu hy0 = (vu)iy * detail::kLatticeY, hy1 = hy0 + detail::kLatticeY;
    const vu hz0 = (vu)iz * detail::kLatticeZ, hz1 = hz0 + detail::kLatticeZ;
    vu hash[2][2][2];  // [cz][cy][cx], shared by the three channels
    for (int cz = 0; cz < 2; ++cz)
        for (int cy = 0; cy < 2; ++cy) {
            const vu hyz = (cy ? hy1 : hy0) ^ (cz ? hz1 : hz0);
            hash[cz][cy][0] = mixLatticeKey(hx0 ^ hyz);
            hash[cz][cy][1] = mixLatticeKey(hx1 ^ hyz);
        }
#pragma GCC unroll 3
    for (int c = 0; c < 3; ++c) {
        NoiseLerpY yz[2];
#pragma GCC unroll 2
        for (int cz = 0; cz < 2; ++cz) {
            const vf rz = cz ? r1[2] : r[2];
            NoiseLerpX x[2];
#pragma GCC unroll 2
            for (int cy = 0; cy < 2; ++cy) {
                const vf ry = cy ? r1[1] : r[1];
                x[cy] = lerpX(noiseCorner(gradient, hash[cz][cy][0], c, r[0], ry, rz),
                              noiseCorner(gradient, hash[cz][cy][1], c, r1[0], ry, rz), f[0]);
            }
            yz[cz] = lerpY(x[0], x[1], f[1]);
        }
        const vf Dz = yz[1].A - yz[0].A;
        value[c] = yz[0].A + f[2] * Dz;
        grad[c][0] = lerp(yz[0].G[0], yz[1].G[0], f[2]) + df[0] * lerp(yz[0].Dx, yz[1].Dx, f[2]);
        grad[c][1] = lerp(yz[0].G[1], yz[1].G[1], f[2]) + df[1] * lerp(yz[0].Dy, yz[1].Dy, f[2]);
        grad[c][2] = lerp(yz[0].G[2], yz[1].G[2], f[2]) + df[2] * Dz;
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

inline vf sqrtLanes(vf x)
{
#if defined(__AVX512F__)
    // The zero-masked form: GCC 12 warns falsely about _mm512_sqrt_ps's undefined pass-through.
    return (vf)_mm512_maskz_sqrt_ps(__mmask16(0xffff), (__m512)x);
#elif defined(__AVX2__)
    return (vf)_mm256_sqrt_ps((__m256)x);
#else
    for (std::size_t i = 0; i < kLanes; ++i) x[i] = __builtin_sqrtf(x[i]);
    return x;
#endif
}

inline bool anyLane(vi mask)
{
#if defined(__AVX512F__)
    return _mm512_test_epi32_mask((__m512i)mask, (__m512i)mask) != 0;
#elif defined(__AVX2__)
    return !_mm256_testz_si256((__m256i)mask, (__m256i)mask);
#else
    int any = 0;
    for (std::size_t i = 0; i < kLanes; ++i) any |= mask[i];
    return any != 0;
#endif
}

inline bool allLanes(vi mask)
{
#if defined(__AVX512F__)
    return _mm512_test_epi32_mask((__m512i)mask, (__m512i)mask) == 0xffff;
#elif defined(__AVX2__)
    return _mm256_movemask_ps((__m256)mask) == 0xff;
#else
    int all = -1;
    for (std::size_t i = 0; i < kLanes; ++i) all &= mask[i];
    return all != 0;
#endif
}

inline vf clampLanes(vf x, float lo, float hi) { return x < lo ? vf{} + lo : (x > hi ? vf{} + hi : x); }

/// n ≤ kLanes values, the missing lanes set to `fill`.
inline vf loadPart(const float* p, std::size_t n, float fill)
{
    if (n == kLanes) return load(p);
    vf v = vf{} + fill;
    for (std::size_t i = 0; i < n; ++i) v[i] = p[i];
    return v;
}

inline void storePart(float* p, vf v, std::size_t n)
{
    if (n == kLanes) return store(p, v);
    for (std::size_t i = 0; i < n; ++i) p[i] = v[i];
}

/// The line vortex's ψ = a Φ g and ∇ψ = a ∇(Φ g) (axisymmetric_potential.h with w = ρ²). The
/// scalar F = Φ g and its gradient are found for the whole block first, kept here, and only then
/// added along the axis a into the jet's twelve arrays: the arithmetic of one vector of points
/// then has no loads, stores or tails in between to hold back the next one's.
void lineVortexFirst(const LineVortexKernel& v, const FirstJetBlockRef& block)
{
    constexpr std::size_t kMax = kKernelBlock;
    const std::size_t count = block.count;
    const float a[3] = {v.axis[0], v.axis[1], v.axis[2]};
    const float* source[3] = {block.x, block.y, block.z};
    alignas(64) float F[kMax], dF[3][kMax];
    for (std::size_t begin = 0; begin < count; begin += kLanes) {
        const std::size_t n = count - begin < kLanes ? count - begin : kLanes;
        vf y[3];
        for (int j = 0; j < 3; ++j) y[j] = loadPart(source[j] + begin, n, source[j][begin]) - v.center[j];
        const vf s = a[0] * y[0] + a[1] * y[1] + a[2] * y[2];
        const vf perp[3] = {y[0] - s * a[0], y[1] - s * a[1], y[2] - s * a[2]};
        const vf w = perp[0] * perp[0] + perp[1] * perp[1] + perp[2] * perp[2];
        const vf q = v.coreRadius2 + w;
        const vf phi = -v.k * logPositive(q);
        const vf phiW = -v.k / q;
        const vf g = v.invLength2 == 0.0f ? vf{} + 1.0f : expNegative(-(s * s) * v.invLength2);
        const vf gs = -2.0f * s * v.invLength2 * g;
        const vf Fw = phiW * g, Fs = phi * gs;
        store(F + begin, phi * g);
        for (int j = 0; j < 3; ++j) store(dF[j] + begin, Fw * (2.0f * perp[j]) + Fs * a[j]);
    }
    for (int l = 0; l < 3; ++l) {
        float* psi = block.psi[l];
        for (std::size_t p = 0; p < count; ++p) psi[p] += a[l] * F[p];
        for (int j = 0; j < 3; ++j) {
            float* grad = block.grad[l][j];
            for (std::size_t p = 0; p < count; ++p) grad[p] += a[l] * dF[j][p];
        }
    }
}

void curlNoiseFirst(const NoiseOctaveKernel* octaves, int octaveCount, const float offset[3],
                    const FirstJetBlockRef& block)
{
    // The block padded to whole vectors (with copies of its last point), and its sums kept
    // here until the end: the inner loop has no tail and no scattered accumulators.
    constexpr std::size_t kMax = kKernelBlock;
    const std::size_t count = block.count;
    if (octaveCount == 0) return;
    const std::size_t padded = (count + kLanes - 1) / kLanes * kLanes;
    alignas(64) float position[3][kMax];
    alignas(64) float sums[12][kMax];  // set by the first octave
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
                float* s = sums[c] + begin;
                store(s, o == 0 ? k.psiScale * value[c] : load(s) + k.psiScale * value[c]);
                for (int j = 0; j < 3; ++j) {
                    s = sums[3 + 3 * c + j] + begin;
                    store(s, o == 0 ? k.gradScale[j] * grad[c][j] : load(s) + k.gradScale[j] * grad[c][j]);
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

constexpr int kHessian[3][3] = {{0, 3, 4}, {3, 1, 5}, {4, 5, 2}};  // potential_jet.h's hessianIndex
constexpr int kThird[3][3][3] = {                                  // obstacle_gauge.h's thirdIndex
    {{0, 3, 4}, {3, 5, 9}, {4, 9, 7}},
    {{3, 5, 9}, {5, 1, 6}, {9, 6, 8}},
    {{4, 9, 7}, {9, 6, 8}, {7, 8, 2}}};

/// A scalar with its gradient and Hessian (each symmetric pair once).
struct SecondJet {
    vf v, g[3], h[6];
};

/// f ← f g by the product rule.
inline void multiplyInto(SecondJet& f, const SecondJet& g)
{
    for (int a = 0; a < 3; ++a)
        for (int b = a; b < 3; ++b) {
            const int ab = kHessian[a][b];
            f.h[ab] = f.h[ab] * g.v + f.g[a] * g.g[b] + f.g[b] * g.g[a] + f.v * g.h[ab];
        }
    for (int a = 0; a < 3; ++a) f.g[a] = f.g[a] * g.v + f.v * g.g[a];
    f.v *= g.v;
}

/// P = K·y + ½ yᵀSy + ⅙ T:yyy with its gradient and Hessian; the value only when asked.
inline void expansionJet(const GaugeKernel& e, const vf y[3], bool withValue, SecondJet& P)
{
    vf Ty[3][3];
    for (int a = 0; a < 3; ++a)
        for (int b = a; b < 3; ++b) {
            Ty[a][b] =
                e.third[kThird[a][b][0]] * y[0] + e.third[kThird[a][b][1]] * y[1] + e.third[kThird[a][b][2]] * y[2];
            Ty[b][a] = Ty[a][b];
        }
    P.v = vf{};
    for (int a = 0; a < 3; ++a) {
        const vf Sy =
            e.strain[kHessian[a][0]] * y[0] + e.strain[kHessian[a][1]] * y[1] + e.strain[kHessian[a][2]] * y[2];
        const vf Tyy = Ty[a][0] * y[0] + Ty[a][1] * y[1] + Ty[a][2] * y[2];
        P.g[a] = e.value[a] + Sy + 0.5f * Tyy;
        if (withValue) P.v += (e.value[a] + 0.5f * Sy + Tyy * (1.0f / 6.0f)) * y[a];
    }
    for (int a = 0; a < 3; ++a)
        for (int b = a; b < 3; ++b) P.h[kHessian[a][b]] = e.strain[kHessian[a][b]] + Ty[a][b];
}

/// The gauge G = ∇φ, φ = Σ_i W_i P_i, subtracted from ψ and ∇ψ (obstacle_gauge.h): a centre's
/// weight and polynomial for every lane, zero where the lane is beyond its reach.
inline void subtractGauge(const GaugeKernel* gauge, std::size_t count, const vf x[3], vf psi[3], vf grad[3][3])
{
    SecondJet phi, rest;  // both set by the first centre that reaches a lane
    bool any = false;
    for (std::size_t i = 0; i < count; ++i) {
        const GaugeKernel& e = gauge[i];
        const vf y[3] = {x[0] - e.centre[0], x[1] - e.centre[1], x[2] - e.centre[2]};
        const vf t = (y[0] * y[0] + y[1] * y[1] + y[2] * y[2] - e.inner2) * e.invSpan;
        if (!anyLane(t < 1.0f)) continue;
        if (!any && allLanes(t <= 0.0f)) {
            // Every lane has full weight on the first centre it meets: W = 1, φ = P (exactly what
            // the products below give), and rest = 0, so no later centre adds anything.
            expansionJet(e, y, false, phi);
            any = true;
            break;
        }
        // w = 1 − S(t) clamped to [0, 1] is exactly 1 (t ≤ 0) and 0 (t ≥ 1) with zero slopes.
        const vf c = clampLanes(t, 0.0f, 1.0f), c2 = c * c, u = 1.0f - c;
        SecondJet w;
        w.v = 1.0f - c2 * c2 * (35.0f - c * (84.0f - c * (70.0f - 20.0f * c)));
        const vf w1 = -140.0f * (c2 * c) * (u * u * u) * e.invSpan;
        const vf w2 = -420.0f * c2 * (u * u) * (1.0f - 2.0f * c) * (e.invSpan * e.invSpan);
        for (int a = 0; a < 3; ++a) w.g[a] = 2.0f * w1 * y[a];
        for (int a = 0; a < 3; ++a)
            for (int b = a; b < 3; ++b) {
                const vf yy = 4.0f * w2 * y[a] * y[b];
                w.h[kHessian[a][b]] = a == b ? yy + 2.0f * w1 : yy;
            }
        SecondJet P;
        expansionJet(e, y, true, P);
        // φ += W P with W = w · rest; then rest ← rest (1 − w). Where w = 1, rest becomes 0 and
        // later centres add nothing, as the reference's early exit.
        SecondJet W = w;
        if (any) multiplyInto(W, rest);
        multiplyInto(W, P);
        if (any) {
            phi.v += W.v;
            for (int a = 0; a < 3; ++a) phi.g[a] += W.g[a];
            for (int s = 0; s < 6; ++s) phi.h[s] += W.h[s];
        } else {
            phi = W;
        }
        w.v = 1.0f - w.v;
        for (vf& g : w.g) g = -g;
        for (vf& h : w.h) h = -h;
        if (any) {
            multiplyInto(rest, w);
        } else {
            rest = w;
        }
        any = true;
    }
    if (!any) return;
    for (int l = 0; l < 3; ++l) {
        psi[l] -= phi.g[l];
        for (int j = 0; j < 3; ++j) grad[l][j] -= phi.h[kHessian[j][l]];
    }
}

/// An obstacle's signed distance d and its gradient n (obstacles.h), branch-free.
inline void signedDistance(const ObstacleKernel& o, const vf x[3], vf& d, vf n[3])
{
    const vf one = vf{} + 1.0f;
    if (o.shape == ObstacleKernel::Shape::Sphere) {
        const vf y[3] = {x[0] - o.center[0], x[1] - o.center[1], x[2] - o.center[2]};
        const vf r = sqrtLanes(y[0] * y[0] + y[1] * y[1] + y[2] * y[2]);
        const vf inv = 1.0f / (r > 0.0f ? r : one);
        for (int a = 0; a < 3; ++a) n[a] = y[a] * inv;
        d = r - o.size[0];
        return;
    }
    if (o.shape == ObstacleKernel::Shape::Box) {
        vf q[3], sign[3], qp[3];
        for (int a = 0; a < 3; ++a) {
            const vf y = x[a] - o.center[a];
            sign[a] = y < 0.0f ? -one : one;
            q[a] = (vf)((vi)y & 0x7fffffff) - o.size[a];
            qp[a] = q[a] > 0.0f ? q[a] : vf{};
        }
        const vi outside = (q[0] > 0.0f) | (q[1] > 0.0f) | (q[2] > 0.0f);
        // Outside: d = (Σ q⁺⁴)^¼, n = σ q⁺³ / d³.
        const vf q4 =
            qp[0] * qp[0] * (qp[0] * qp[0]) + qp[1] * qp[1] * (qp[1] * qp[1]) + qp[2] * qp[2] * (qp[2] * qp[2]);
        const vf dist = sqrtLanes(sqrtLanes(q4));
        const vf inv = 1.0f / (outside ? dist : one), inv3 = inv * inv * inv;
        // Inside: d = max q, n = σ along the first axis of the largest q.
        const vi yOverX = q[1] > q[0];
        const vf q01 = yOverX ? q[1] : q[0];
        const vi zOverXY = q[2] > q01;
        const vf inner = zOverXY ? q[2] : q01;
        const vi pick[3] = {~yOverX & ~zOverXY, yOverX & ~zOverXY, zOverXY};
        d = outside ? dist : inner;
        for (int a = 0; a < 3; ++a)
            n[a] = outside ? sign[a] * (qp[a] * qp[a] * qp[a]) * inv3 : (pick[a] ? sign[a] : vf{});
        return;
    }
    d = x[2] - o.center[2];  // the ground
    n[0] = vf{}, n[1] = vf{}, n[2] = one;
}

void finishFirst(const FirstFinish& finish, const FirstJetBlockRef& block, float* const u[3])
{
    const ObstacleStage& stage = finish.obstacles;
    const bool obstacles = stage.gaugeCount + stage.obstacleCount > 0 || stage.extraFactor[0];
    const float* H = finish.halfWind;
    const float* source[3] = {block.x, block.y, block.z};
    for (std::size_t begin = 0; begin < block.count; begin += kLanes) {
        const std::size_t n = block.count - begin < kLanes ? block.count - begin : kLanes;
        vf x[3], psi[3], grad[3][3];
        for (int a = 0; a < 3; ++a) x[a] = loadPart(source[a] + begin, n, source[a][begin]);
        for (int l = 0; l < 3; ++l) {
            psi[l] = loadPart(block.psi[l] + begin, n, 0.0f);
            for (int j = 0; j < 3; ++j) grad[l][j] = loadPart(block.grad[l][j] + begin, n, 0.0f);
        }
        // The uniform flows: ψ += H × (x − o) + c, ∇ψ += the constant antisymmetric part.
        const vf y[3] = {x[0] - finish.origin[0], x[1] - finish.origin[1], x[2] - finish.origin[2]};
        psi[0] += (H[1] * y[2] - H[2] * y[1]) + finish.offset[0];
        psi[1] += (H[2] * y[0] - H[0] * y[2]) + finish.offset[1];
        psi[2] += (H[0] * y[1] - H[1] * y[0]) + finish.offset[2];
        grad[0][1] -= H[2], grad[0][2] += H[1];
        grad[1][0] += H[2], grad[1][2] -= H[0];
        grad[2][0] -= H[1], grad[2][1] += H[0];
        if (obstacles) {
            subtractGauge(stage.gauge, stage.gaugeCount, x, psi, grad);
            // A = Π ramp(d_i / d0_i); ramp(r) = (15r − 10r³ + 3r⁵)/8 on [−1, 1], ±1 beyond.
            vf A = vf{} + 1.0f, dA[3] = {vf{}, vf{}, vf{}};
            for (std::size_t i = 0; i < stage.obstacleCount; ++i) {
                const ObstacleKernel& o = stage.obstacles[i];
                vf d, normal[3];
                signedDistance(o, x, d, normal);
                const vf unclamped = d * o.invInfluence;
                if (allLanes(unclamped >= 1.0f)) continue;  // A × 1, ∇A × 1 + A × 0: unchanged
                const vf r = clampLanes(unclamped, -1.0f, 1.0f), r2 = r * r, q = 1.0f - r2;
                const vf f = r * (15.0f - r2 * (10.0f - 3.0f * r2)) * 0.125f;
                const vf slope = 1.875f * (q * q) * o.invInfluence;
                for (int a = 0; a < 3; ++a) dA[a] = A * (slope * normal[a]) + f * dA[a];
                A *= f;
            }
            if (stage.extraFactor[0]) {
                const vf e = loadPart(stage.extraFactor[0] + begin, n, 1.0f);
                for (int a = 0; a < 3; ++a) dA[a] = A * loadPart(stage.extraFactor[1 + a] + begin, n, 0.0f) + e * dA[a];
                A *= e;
            }
            // ψ ← A ψ: ∂_j(A ψ_l) = A ∂_j ψ_l + ∂_j A ψ_l (ψ itself is not needed after this).
            for (int l = 0; l < 3; ++l)
                for (int j = 0; j < 3; ++j) grad[l][j] = A * grad[l][j] + dA[j] * psi[l];
        }
        storePart(u[0] + begin, grad[2][1] - grad[1][2], n);
        storePart(u[1] + begin, grad[0][2] - grad[2][0], n);
        storePart(u[2] + begin, grad[1][0] - grad[0][1], n);
    }
}

void nearObstacles(const ObstacleKernel* obstacles, std::size_t obstacleCount, float margin, const float* px,
                   const float* py, const float* pz, std::size_t count, std::uint8_t* near)
{
    for (std::size_t begin = 0; begin < count; begin += kLanes) {
        const std::size_t n = count - begin < kLanes ? count - begin : kLanes;
        const vf x[3] = {loadPart(px + begin, n, px[begin]), loadPart(py + begin, n, py[begin]),
                         loadPart(pz + begin, n, pz[begin])};
        vi outside = vi{} - 1;  // surely outside every obstacle so far
        for (std::size_t i = 0; i < obstacleCount; ++i) {
            const ObstacleKernel& o = obstacles[i];
            const vf y[3] = {x[0] - o.center[0], x[1] - o.center[1], x[2] - o.center[2]};
            if (o.shape == ObstacleKernel::Shape::Sphere) {
                const float reach = o.size[0] + margin;
                outside &= y[0] * y[0] + y[1] * y[1] + y[2] * y[2] > reach * reach;
            } else if (o.shape == ObstacleKernel::Shape::Box) {
                vi beyond = vi{};
                for (int a = 0; a < 3; ++a) beyond |= (vf)((vi)y[a] & 0x7fffffff) - o.size[a] > margin;
                outside &= beyond;
            } else {
                outside &= y[2] > margin;
            }
        }
        for (std::size_t i = 0; i < n; ++i) near[begin + i] = outside[i] ? 0 : 1;
    }
}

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

/// sin 2πv and cos 2πv (Cephes' sinf and cosf polynomials on [−π/4, π/4] after reducing v to
/// a quarter turn), to about 1e-7.
inline void sinCosTurns(vf v, vf& sine, vf& cosine)
{
    const vf w = v - __builtin_convertvector(floorToInt(v + 0.5f), vf);           // [−½, ½]
    const vf quarter = __builtin_convertvector(floorToInt(4.0f * w + 0.5f), vf);  // −2 … 2
    const vf t = (w - 0.25f * quarter) * 6.28318530717958648f;                    // [−π/4, π/4]
    const vf t2 = t * t;
    const vf s = t + t * t2 * (-1.6666654611e-1f + t2 * (8.3321608736e-3f + t2 * -1.9515295891e-4f));
    const vf c = 1.0f - 0.5f * t2 +
                 t2 * t2 * (4.166664568298827e-2f + t2 * (-1.388731625493765e-3f + t2 * 2.443315711809948e-5f));
    const vi q = __builtin_convertvector(quarter, vi) & 3;  // the angle is t + q π/2
    sine = q == 0 ? s : (q == 1 ? c : (q == 2 ? -s : -c));
    cosine = q == 0 ? c : (q == 1 ? -s : (q == 2 ? -c : s));
}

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

extern const SimdKernels kKernels;
const SimdKernels kKernels{WINDFX_SIMD_NAME, &curlNoiseFirst, &lineVortexFirst,
                           &finishFirst,     &gaussianKicks,  &counterGaussianKicks,
                           &nearObstacles,   &deathMarks,     &linearImplicitSolve};

}  // namespace windfx::WINDFX_SIMD_NAMESPACE
