// The lanes of one native register and what every kernel does with them, for the kernel
// implementation headers (simd_dispatch.h): each includes this once, with WINDFX_SIMD_NAMESPACE
// defined, and is compiled once per instruction set. Everything here has internal linkage, inside
// a namespace of its own per instruction set, so no function compiled for AVX-512 can be the copy
// the linker keeps for a machine without it: include no header with out-of-line code beside it.
#ifndef WINDFX_SIMD_NAMESPACE
#error "define WINDFX_SIMD_NAMESPACE before including simd_lanes.h"
#endif
#pragma once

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

}  // namespace

}  // namespace windfx::WINDFX_SIMD_NAMESPACE
