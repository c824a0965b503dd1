// The bodies of the SIMD kernels (simd_kernels.h), written once with GCC's vector extensions
// and compiled once per instruction set, a vector being one native register: 16 lanes with
// AVX-512, 8 with AVX2, 4 with the baseline. Only the gradient lookup is written per
// instruction set. Included by exactly one .cpp per path, which defines WINDFX_SIMD_NAMESPACE
// first. Everything here has internal linkage or lives in that namespace, so code built for
// one instruction set never stands in for another's.
//
// No includes beyond these (core/simd_lanes.h holds the lanes' helpers every kernel shares): an
// inline function of another header, emitted here with AVX-512 instructions, could be the copy
// the linker keeps for the whole program.
#ifndef WINDFX_SIMD_NAMESPACE
#error "define WINDFX_SIMD_NAMESPACE before including simd_kernels_impl.h"
#endif

#include "core/simd_lanes.h"
#include "fields/gradient_noise.h"  // only its constants: the lattice multipliers and gradients
#include "fields/simd_kernels.h"

namespace windfx::WINDFX_SIMD_NAMESPACE {

namespace {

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

/// The argument t = (offset + slope s + 1)/2 of the vortex's ground cut τ = smootherstep(t).
inline vf cutArgument(const LineVortexKernel& v, vf s) { return (v.cutOffset + v.cutSlope * s + 1.0f) * 0.5f; }

/// The axial fade g(s) = exp(−s²/L²) and dg/ds.
inline void axialFade(const LineVortexKernel& v, vf s, vf& g, vf& gs)
{
    g = v.invLength2 == 0.0f ? vf{} + 1.0f : expNegative(-(s * s) * v.invLength2);
    gs = -2.0f * s * v.invLength2 * g;
}

/// g ← g τ(s) and its derivative, τ = smootherstep(t) with t clamped to [0, 1]; none without a cut.
inline void applyCut(const LineVortexKernel& v, vf s, vf& g, vf& gs)
{
    if (!v.cut) return;
    const vf t = clampLanes(cutArgument(v, s), 0.0f, 1.0f);
    const vf r = t * (1.0f - t);
    const vf tau = t * t * t * (t * (t * 6.0f - 15.0f) + 10.0f);
    const vf tauS = (15.0f * v.cutSlope) * (r * r);
    gs = gs * tau + g * tauS;
    g *= tau;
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
        vf fade, fadeS;
        axialFade(v, s, fade, fadeS);
        vf g = fade, gs = fadeS;
        applyCut(v, s, g, gs);
        if (v.image == LineVortexKernel::Image::Vertical) {
            // The image about the same line: ρ and Φ are shared, and ds'/ds = −1.
            const vf sImage = -s - v.imageShift;
            if (!v.cut || anyLane(cutArgument(v, sImage) > 0.0f)) {  // else τ(s') = 0 in every lane
                vf gImage = fade, gsImage = -fadeS;                  // a vortex centred on the ground: s' = −s
                if (v.imageShift != 0.0f) axialFade(v, sImage, gImage, gsImage);
                applyCut(v, sImage, gImage, gsImage);
                g += gImage, gs -= gsImage;
            }
        }
        if (v.image == LineVortexKernel::Image::Horizontal) {
            // With the image: Φ − Φ' = −k ln(q / q'), one logarithm; 1/q and 1/q' from one
            // division. The axis is horizontal, so s and the fade are the image's too, and
            // perp' = perp + (0, 0, z_c − z_c') (the axis' point moves, its direction does not).
            const vf perpImage2 = perp[2] + (v.center[2] - v.imageCentreZ);
            const vf qImage = v.coreRadius2 + (perp[0] * perp[0] + perp[1] * perp[1] + perpImage2 * perpImage2);
            const vf inv = 1.0f / (q * qImage);
            const vf both = -v.k * logPositive(q * q * inv);
            const vf gw = -v.k * g;
            const vf w0 = gw * (qImage * inv), w1 = gw * (q * inv), Fs = both * gs;
            store(F + begin, both * g);
            store(dF[0] + begin, (w0 - w1) * (2.0f * perp[0]) + Fs * a[0]);
            store(dF[1] + begin, (w0 - w1) * (2.0f * perp[1]) + Fs * a[1]);
            store(dF[2] + begin, w0 * (2.0f * perp[2]) - w1 * (2.0f * perpImage2) + Fs * a[2]);
            continue;
        }
        const vf phi = -v.k * logPositive(q);
        const vf phiW = -v.k / q;
        const vf Fw = phiW * g, Fs = phi * gs;
        store(F + begin, phi * g);
        for (int j = 0; j < 3; ++j) store(dF[j] + begin, Fw * (2.0f * perp[j]) + Fs * a[j]);
    }
    for (int l = 0; l < 3; ++l) {
        if (a[l] == 0.0f) continue;  // an axis along x, y or z adds to one component only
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
    if (octaveCount == 0) {
        if (!block.overwrite) return;
        for (int c = 0; c < 3; ++c) {
            for (std::size_t p = 0; p < count; ++p) block.psi[c][p] = 0.0f;
            for (int j = 0; j < 3; ++j)
                for (std::size_t p = 0; p < count; ++p) block.grad[c][j][p] = 0.0f;
        }
        return;
    }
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
        if (block.overwrite) {
            std::memcpy(block.psi[c], sums[c], count * sizeof(float));
            for (int j = 0; j < 3; ++j) std::memcpy(block.grad[c][j], sums[3 + 3 * c + j], count * sizeof(float));
            continue;
        }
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

/// u += ∇×(B ψ_r) for one moving solid (RigidKernel), from the obstacles' distances and normals.
inline void addRigidMotion(const ObstacleStage& stage, const RigidKernel& m, const vf* distance, const vf (*normals)[3],
                           const vf x[3], vf u[3])
{
    const std::uint32_t i = m.obstacle;
    const float inv = stage.obstacles[i].invInfluence;
    const vf di = distance[i], unclamped = di * inv;
    if (allLanes(unclamped >= 1.0f)) return;  // beyond its ramp B = 0
    const vf* ni = normals[i];
    // B = 1 − a, ∇B = −a' n.
    const vf r = clampLanes(unclamped, 0.0f, 1.0f), r2 = r * r, q = 1.0f - r2;
    const vf slope = unclamped >= 0.0f ? 1.875f * (q * q) * inv : vf{};
    vf B = 1.0f - r * (15.0f - r2 * (10.0f - 3.0f * r2)) * 0.125f;
    vf dB[3] = {-slope * ni[0], -slope * ni[1], -slope * ni[2]};
    for (std::size_t j = 0; j < stage.obstacleCount; ++j) {
        if (j == i) continue;
        // s = ramp(ρ), ρ = d_j / S, S = d_i + d_j: ∇ρ = (n_j − ρ (n_i + n_j)) / S; 0 inside solid j,
        // 1 inside solid i.
        const vf dj = distance[j], S = di + dj;
        const vi inJ = dj <= 0.0f, inI = (di <= 0.0f) | (S <= 0.0f);
        const vf invS = 1.0f / (inJ | inI ? vf{} + 1.0f : S);
        const vf rho = clampLanes(dj * invS, 0.0f, 1.0f), rho2 = rho * rho, p = 1.0f - rho2;
        vf s = rho * (15.0f - rho2 * (10.0f - 3.0f * rho2)) * 0.125f;
        vf ds = 1.875f * (p * p) * invS;
        s = inJ ? vf{} : (inI ? vf{} + 1.0f : s);
        ds = inJ | inI ? vf{} : ds;
        for (int a = 0; a < 3; ++a) {
            const vf gradS = ds * (normals[j][a] - rho * (ni[a] + normals[j][a]));
            dB[a] = dB[a] * s + B * gradS;
        }
        B *= s;
    }
    const vf y[3] = {x[0] - m.origin[0], x[1] - m.origin[1], x[2] - m.origin[2]};
    const float* V = m.velocity;
    const float* w = m.spin;
    const vf y2 = y[0] * y[0] + y[1] * y[1] + y[2] * y[2];
    const vf psi[3] = {0.5f * (V[1] * y[2] - V[2] * y[1]) - 0.5f * y2 * w[0],
                       0.5f * (V[2] * y[0] - V[0] * y[2]) - 0.5f * y2 * w[1],
                       0.5f * (V[0] * y[1] - V[1] * y[0]) - 0.5f * y2 * w[2]};
    const vf own[3] = {V[0] + (w[1] * y[2] - w[2] * y[1]), V[1] + (w[2] * y[0] - w[0] * y[2]),
                       V[2] + (w[0] * y[1] - w[1] * y[0])};
    u[0] += B * own[0] + (dB[1] * psi[2] - dB[2] * psi[1]);
    u[1] += B * own[1] + (dB[2] * psi[0] - dB[0] * psi[2]);
    u[2] += B * own[2] + (dB[0] * psi[1] - dB[1] * psi[0]);
}

void finishFirst(const FirstFinish& finish, const FirstJetBlockRef& block, float* const u[3])
{
    const ObstacleStage& stage = finish.obstacles;
    const GroundStage& ground = finish.ground;
    const bool obstacles = stage.gaugeCount + stage.obstacleCount > 0 || stage.extraFactor[0];
    const float* H = finish.halfWind;
    const float* source[3] = {block.x, block.y, block.z};
    vf distance[kRigidStageObstacles], normals[kRigidStageObstacles][3];  // kept for the rigid motions
    for (std::size_t begin = 0; begin < block.count; begin += kLanes) {
        const std::size_t n = block.count - begin < kLanes ? block.count - begin : kLanes;
        vf x[3], psi[3], grad[3][3];
        for (int a = 0; a < 3; ++a) x[a] = loadPart(source[a] + begin, n, source[a][begin]);
        for (int l = 0; l < 3; ++l) {
            psi[l] = loadPart(block.psi[l] + begin, n, 0.0f);
            for (int j = 0; j < 3; ++j) grad[l][j] = loadPart(block.grad[l][j] + begin, n, 0.0f);
        }
        // The ramped part (the ground's, else the jet itself) receives the uniform flows.
        vf rampedPsi[3], rampedGrad[3][3];
        vf* toPsi = psi;
        vf(*toGrad)[3] = grad;
        if (ground.present) {
            for (int l = 0; l < 3; ++l) {
                rampedPsi[l] = loadPart(ground.psi[l] + begin, n, 0.0f);
                for (int j = 0; j < 3; ++j) rampedGrad[l][j] = loadPart(ground.grad[l][j] + begin, n, 0.0f);
            }
            toPsi = rampedPsi;
            toGrad = rampedGrad;
        }
        // The uniform flows: ψ += H × (x − o) + c, ∇ψ += the constant antisymmetric part.
        const vf y[3] = {x[0] - finish.origin[0], x[1] - finish.origin[1], x[2] - finish.origin[2]};
        toPsi[0] += (H[1] * y[2] - H[2] * y[1]) + finish.offset[0];
        toPsi[1] += (H[2] * y[0] - H[0] * y[2]) + finish.offset[1];
        toPsi[2] += (H[0] * y[1] - H[1] * y[0]) + finish.offset[2];
        toGrad[0][1] -= H[2], toGrad[0][2] += H[1];
        toGrad[1][0] += H[2], toGrad[1][2] -= H[0];
        toGrad[2][0] -= H[1], toGrad[2][1] += H[0];
        if (ground.present) {
            // Over the ground: ψ += (z − h)(V_y, −V_x, 0).
            const vf height = x[2] - ground.height;
            toPsi[0] += finish.groundWind[1] * height;
            toPsi[1] -= finish.groundWind[0] * height;
            toGrad[0][2] += finish.groundWind[1];
            toGrad[1][2] -= finish.groundWind[0];
        }
        if (ground.present) {
            // ψ ← ψ + A ψ_r with A = ramp((z − h)/d0): ∂_j(A ψ_r,l) = A ∂_j ψ_r,l + δ_j3 A' ψ_r,l.
            const vf height = x[2] - ground.height;
            const vf r = clampLanes(height * ground.invRamp, 0.0f, 1.0f), r2 = r * r, q = 1.0f - r2;
            const vf A = r * (15.0f - r2 * (10.0f - 3.0f * r2)) * 0.125f;
            const vf slope = height >= 0.0f ? 1.875f * (q * q) * ground.invRamp : vf{};
            for (int l = 0; l < 3; ++l) {
                psi[l] += A * rampedPsi[l];
                for (int j = 0; j < 3; ++j) grad[l][j] += A * rampedGrad[l][j];
                grad[l][2] += slope * rampedPsi[l];
            }
        }
        if (obstacles) {
            subtractGauge(stage.gauge, stage.gaugeCount, x, psi, grad);
            // A = Π ramp(d_i / d0_i); ramp(r) = (15r − 10r³ + 3r⁵)/8 on [0, 1], 0 inside, 1 beyond.
            vf A = vf{} + 1.0f, dA[3] = {vf{}, vf{}, vf{}};
            for (std::size_t i = 0; i < stage.obstacleCount; ++i) {
                const ObstacleKernel& o = stage.obstacles[i];
                vf d, normal[3];
                signedDistance(o, x, d, normal);
                if (stage.rigidCount) {
                    distance[i] = d;
                    for (int a = 0; a < 3; ++a) normals[i][a] = normal[a];
                }
                const vf unclamped = d * o.invInfluence;
                if (allLanes(unclamped >= 1.0f)) continue;  // A × 1, ∇A × 1 + A × 0: unchanged
                const vf r = clampLanes(unclamped, 0.0f, 1.0f), r2 = r * r, q = 1.0f - r2;
                const vf f = r * (15.0f - r2 * (10.0f - 3.0f * r2)) * 0.125f;
                const vf slope = unclamped >= 0.0f ? 1.875f * (q * q) * o.invInfluence : vf{};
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
        vf w[3] = {grad[2][1] - grad[1][2], grad[0][2] - grad[2][0], grad[1][0] - grad[0][1]};
        for (std::size_t k = 0; k < stage.rigidCount; ++k)
            addRigidMotion(stage, stage.rigid[k], distance, normals, x, w);
        if (ground.present) {
            const vi below = x[2] < ground.height;  // the solid ground holds still air
            for (vf& c : w) c = below ? vf{} : c;
        }
        for (int a = 0; a < 3; ++a) storePart(u[a] + begin, w[a], n);
    }
}

}  // namespace

extern const SimdKernels kKernels;
const SimdKernels kKernels{WINDFX_SIMD_NAME, &curlNoiseFirst, &lineVortexFirst, &finishFirst};

}  // namespace windfx::WINDFX_SIMD_NAMESPACE
