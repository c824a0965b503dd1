#pragma once
// Re-centring the summed potential on each obstacle.
//
// Adding a gradient ∇χ to ψ leaves the free wind ∇×ψ unchanged, but the obstacles multiply the
// summed potential by A, and on a surface (A = 0) the wind is ∇A × ψ: it depends on the gauge.
// A breeze ψ = ½ U × (x − o) with o far from the obstacle, or a line vortex ψ = a Φ(ρ²) with Φ
// growing like ln ρ, put a large, slowly varying ψ on an obstacle metres away, and ∇A × ψ made
// a strong one-sided jet round it. So near each obstacle i we subtract from the summed,
// windowed, masked potential (before the obstacles' A) a polynomial gradient ∇P_i,
//   P_i(x) = K·y + ½ yᵀ S y + ⅙ T:yyy,   y = x − g_i   (S, T symmetric),
// fitted at the evaluation time t by least squares to ψ on a lattice of 5³ points about the
// gauge centre g_i that spans the obstacle and half its ramp distance: the gradient part of ψ
// over the obstacle, which is what a gauge can remove. What is left is ψ's rotational part, and
// the least-squares fit leaves the smallest one over the obstacle's own shape: round a cube a
// uniform flow keeps ½ U × (x − g_i), the breeze centred on it; along a long wall it keeps the
// two-dimensional stream function that carries the flow over the wall rather than round its ends.
//  - A Taylor expansion at g_i alone is not enough: a vortex's axial fade exp(−s²/L²) has zero
//    slope at g_i and changes by 70 % over a 4.5 m building (measured: walls 4.5 and 3.1 m/s
//    instead of 3.6 and 3.6); the fit sees the whole obstacle.
//  - Curl noise is left out of the fit. Its potential is bounded and zero-mean (not the large
//    offset this removes), and a cubic fitted to a pattern finer than the lattice aliases it.
//
// Several obstacles cannot share one centre, so the gauge field is
//   G = ∇φ,   φ = Σ_i W_i(x) P_i(x),   W_i = w_i Π_{j before i} (1 − w_j),
// where w_i = 1 within obstacle i's reach (bounding radius plus ramp distance) and falls to 0
// beyond it (a septic smoothstep in r², C³). Obstacles are ordered by reach, smallest first: where a
// small obstacle stands within a large one's reach the small one is fully re-centred on itself,
// and ΣW_i = 1 − Π(1 − w_i) = 1 wherever some w_i = 1, so G blends fits and never adds two of
// them up. G is a gradient, so ∇×G = 0 identically and the free wind is exactly unchanged;
// φ's derivatives are stored once per symmetric set of indices (G_l = ∂_l φ, ∂_j G_l = ∂_jl φ,
// ∂_jk G_l = ∂_jkl φ), so that cancellation is exact in floating point too.
//
// g_i is the obstacle's centre. An obstacle whose ramp zone meets the ground is one obstacle
// with its mirror image to the wind (the ground meets the wind by images, wind_field.h): g_i is
// on the ground, the lattice spans the obstacle above it, and P_i keeps only the terms odd in
// z − h (K_z, S_xz, S_yz, T_xxz, T_xyz, T_yyz, T_zzz). Then ∇P_i has no tangential part on the
// ground, and the re-centring leaves the ground's no-flux condition exact.
//
// The fits are computed once per evaluation time (WindField::sample evaluates the free
// potential at every lattice point, in double, before its blocks), so float and double
// sampling use the same coefficients and the wind stays a function of position and time alone.
#include <memory>
#include <optional>
#include <vector>

#include "fields/obstacles.h"

namespace windfx {

/// Where an obstacle re-centres the potential, fixed at construction.
struct GaugeCentre {
    Vec3d centre;           // g_i, m
    double inner;           // w = 1 for r ≤ inner, m
    double outer;           // w = 0 for r ≥ outer, m
    Vec3d fitHalf;          // half extents of the fit lattice about g_i, m
    bool grounded = false;  // on the ground: the lattice above it, P odd in z − h
    // The kGaugeCoefficients × 3·kGaugeFitPoints least-squares solve, row-major: it depends on the
    // lattice's shape alone (fitHalf, grounded), so a moving obstacle's copies share one.
    std::shared_ptr<const std::vector<double>> fit;

    /// Fit point k (k < kGaugeFitPoints): the 5 × 5 × 5 lattice g_i + fitHalf ⊙ {−1, −½, 0, ½, 1}³,
    /// or {0, ¼, ½, ¾, 1} in z when grounded.
    Vec3d fitPoint(int k) const;
};

inline constexpr int kGaugeFitPoints = 125;
inline constexpr int kGaugeCoefficients = 19;  // K (3), S (6), T (10)

/// The gauge centre of a box-shaped region (an obstacle, or a cluster of them) with bounding
/// radius `radius` and ramp distance d0.
/// With `solve` false the fit is left empty, for a caller that has the solve of the same shape.
GaugeCentre gaugeCentre(Vec3d centre, const Vec3d& halfSize, double radius, double d0, bool hasGround,
                        double groundHeight, double groundRamp, bool solve = true);
/// The least-squares solve of a centre's lattice (its fitHalf and grounded).
std::shared_ptr<const std::vector<double>> gaugeFitSolve(const GaugeCentre& c);

/// The gauge centre of one obstacle; none for the ground. Its ramp distance must be set.
std::optional<GaugeCentre> gaugeCentre(const Obstacle& o, bool hasGround, double groundHeight, double groundRamp);

/// Points on an obstacle's surface where breezeResidual looks (none for the ground).
std::vector<Vec3d> residualSamples(const Obstacle& o);

/// The largest potential a breeze of 1 m/s leaves on the surface points after the gauge fit
/// about `c`, over the breeze's directions (horizontal ones for a grounded centre): the flux per
/// metre the obstacle's ramp turns aside, in m²/s per m/s (wind_field.cpp sets the ramp
/// distance by it).
double breezeResidual(const GaugeCentre& c, const std::vector<Vec3d>& surface);

/// The gradient ∇P_i fitted to ψ about one gauge centre at one time.
struct GaugeExpansion {
    Vec3d centre;
    double inner, outer;
    double value[3];   // K, m²/s
    double strain[6];  // S, hessianIndex(a, b), m/s
    double third[10];  // T, detail::thirdIndex(a, b, c), 1/s
};

/// Fits ∇P to the free potential ψ(fitPoint(k)) = psi[k] (least squares).
GaugeExpansion fitGauge(const GaugeCentre& where, const Vec3d* psi);

/// The expansion in float for the SIMD kernel, rounded as the scalar float path rounds it.
GaugeKernel gaugeKernel(const GaugeExpansion& e);

namespace detail {

/// A scalar with its derivatives up to the third at one point (symmetric, each stored once).
template <class T>
struct ThirdOrderJet {
    T v;
    T g[3];
    T h[6];   // hessianIndex(a, b)
    T t[10];  // thirdIndex(a, b, c)
};

constexpr int thirdIndex(int a, int b, int c)
{
    // Sorted triples: 000 111 222 001 002 011 112 022 122 012.
    constexpr int table[3][3][3] = {
        {{0, 3, 4}, {3, 5, 9}, {4, 9, 7}}, {{3, 5, 9}, {5, 1, 6}, {9, 6, 8}}, {{4, 9, 7}, {9, 6, 8}, {7, 8, 2}}};
    return table[a][b][c];
}

/// The sorted index triples, in thirdIndex order.
inline constexpr int kTriples[10][3] = {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}, {0, 0, 1}, {0, 0, 2},
                                        {0, 1, 1}, {1, 1, 2}, {0, 2, 2}, {1, 2, 2}, {0, 1, 2}};

/// f ← f g by the product rule (third derivatives only when Third).
template <bool Third, class T>
void multiplyInto(ThirdOrderJet<T>& f, const ThirdOrderJet<T>& g)
{
    if constexpr (Third) {
        for (int i = 0; i < 10; ++i) {
            const int a = kTriples[i][0], b = kTriples[i][1], c = kTriples[i][2];
            const int ab = hessianIndex(a, b), ac = hessianIndex(a, c), bc = hessianIndex(b, c);
            f.t[i] = f.t[i] * g.v + f.h[ab] * g.g[c] + f.h[ac] * g.g[b] + f.h[bc] * g.g[a] + f.g[a] * g.h[bc] +
                     f.g[b] * g.h[ac] + f.g[c] * g.h[ab] + f.v * g.t[i];
        }
    }
    for (int a = 0; a < 3; ++a)
        for (int b = a; b < 3; ++b) {
            const int ab = hessianIndex(a, b);
            f.h[ab] = f.h[ab] * g.v + f.g[a] * g.g[b] + f.g[b] * g.g[a] + f.v * g.h[ab];
        }
    for (int a = 0; a < 3; ++a) f.g[a] = f.g[a] * g.v + f.v * g.g[a];
    f.v *= g.v;
}

/// sum ← sum + f g (third derivatives only when Third).
template <bool Third, class T>
void addProduct(ThirdOrderJet<T>& sum, const ThirdOrderJet<T>& f, const ThirdOrderJet<T>& g)
{
    ThirdOrderJet<T> p = f;
    multiplyInto<Third>(p, g);
    sum.v += p.v;
    for (int a = 0; a < 3; ++a) sum.g[a] += p.g[a];
    for (int s = 0; s < 6; ++s) sum.h[s] += p.h[s];
    if constexpr (Third)
        for (int i = 0; i < 10; ++i) sum.t[i] += p.t[i];
}

/// w(r²) = 1 − S((r² − inner²)/(outer² − inner²)), S(t) = 35t⁴ − 84t⁵ + 70t⁶ − 20t⁷ (C³ at both
/// ends), with its derivatives at offset y from the centre; false where w = 0.
template <bool Third, class T>
bool blendWeight(double inner, double outer, const T y[3], ThirdOrderJet<T>& w)
{
    const T s0 = T(inner * inner), s1 = T(outer * outer), inv = T(1) / (s1 - s0);
    const T t = (y[0] * y[0] + y[1] * y[1] + y[2] * y[2] - s0) * inv;
    if (t >= T(1)) return false;
    w = ThirdOrderJet<T>{};
    w.v = T(1);
    if (t <= T(0)) return true;
    const T t2 = t * t, t3 = t2 * t, u = T(1) - t;
    w.v = T(1) - t2 * t2 * (T(35) - t * (T(84) - t * (T(70) - T(20) * t)));
    const T w1 = -T(140) * t3 * u * u * u * inv;
    const T w2 = -T(420) * t2 * u * u * (T(1) - T(2) * t) * inv * inv;
    // With ∂s = 2y, ∂²s = 2I:  ∂_a w = 2w' y_a,  ∂_ab w = 4w'' y_a y_b + 2w' δ_ab,
    //   ∂_abc w = 8w''' y_a y_b y_c + 4w'' (δ_ab y_c + δ_ac y_b + δ_bc y_a).
    for (int a = 0; a < 3; ++a) w.g[a] = T(2) * w1 * y[a];
    for (int a = 0; a < 3; ++a)
        for (int b = a; b < 3; ++b) w.h[hessianIndex(a, b)] = T(4) * w2 * y[a] * y[b] + (a == b ? T(2) * w1 : T(0));
    if constexpr (Third) {
        const T w3 = -T(840) * t * u * (T(1) - T(5) * t + T(5) * t2) * inv * inv * inv;
        for (int i = 0; i < 10; ++i) {
            const int a = kTriples[i][0], b = kTriples[i][1], c = kTriples[i][2];
            w.t[i] = T(8) * w3 * y[a] * y[b] * y[c] +
                     T(4) * w2 * ((a == b ? y[c] : T(0)) + (a == c ? y[b] : T(0)) + (b == c ? y[a] : T(0)));
        }
    }
    return true;
}

/// P = K·y + ½ yᵀSy + ⅙ T:yyy:  ∂_a P = K_a + S_ab y_b + ½ T_abc y_b y_c,
/// ∂_ab P = S_ab + T_abc y_c,  ∂_abc P = T_abc.
template <bool Third, class T>
void expansionJet(const GaugeExpansion& e, const T y[3], ThirdOrderJet<T>& P)
{
    T Ty[3][3];  // T_abc y_c
    for (int a = 0; a < 3; ++a)
        for (int b = 0; b < 3; ++b) {
            Ty[a][b] = T(0);
            for (int c = 0; c < 3; ++c) Ty[a][b] += T(e.third[thirdIndex(a, b, c)]) * y[c];
        }
    P.v = T(0);
    for (int a = 0; a < 3; ++a) {
        T Sy = T(0), Tyy = T(0);
        for (int b = 0; b < 3; ++b) {
            Sy += T(e.strain[hessianIndex(a, b)]) * y[b];
            Tyy += Ty[a][b] * y[b];
        }
        P.g[a] = T(e.value[a]) + Sy + T(0.5) * Tyy;
        P.v += (T(e.value[a]) + T(0.5) * Sy + Tyy / T(6)) * y[a];
    }
    for (int a = 0; a < 3; ++a)
        for (int b = a; b < 3; ++b) P.h[hessianIndex(a, b)] = T(e.strain[hessianIndex(a, b)]) + Ty[a][b];
    if constexpr (Third)
        for (int i = 0; i < 10; ++i) P.t[i] = T(e.third[i]);
}

template <bool Third, class T>
void subtractGauge(PotentialJetBlock<T>& jet, const PositionBlock<T>& x, const std::vector<GaugeExpansion>& gauge)
{
    for (std::size_t p = 0; p < x.count; ++p) {
        ThirdOrderJet<T> phi{}, rest{}, w, P, W;
        rest.v = T(1);
        bool restIsOne = true, any = false;
        for (const GaugeExpansion& e : gauge) {
            const T y[3] = {x.x[p] - T(e.centre.x), x.y[p] - T(e.centre.y), x.z[p] - T(e.centre.z)};
            if (!blendWeight<Third>(e.inner, e.outer, y, w)) continue;
            expansionJet<Third>(e, y, P);
            // φ += W_i P_i with W_i = w_i Π_{j before i} (1 − w_j) = w_i · rest.
            W = w;
            if (!restIsOne) multiplyInto<Third>(W, rest);
            addProduct<Third>(phi, W, P);
            any = true;
            if (w.v == T(1)) break;  // rest = 0 from here on: later centres get no weight
            w.v = T(1) - w.v;        // w ← 1 − w
            for (T& c : w.g) c = -c;
            for (T& c : w.h) c = -c;
            if constexpr (Third)
                for (T& c : w.t) c = -c;
            if (restIsOne) {
                rest = w;
                restIsOne = false;
            } else {
                multiplyInto<Third>(rest, w);
            }
        }
        if (!any) continue;
        for (int l = 0; l < 3; ++l) {
            jet.psi[l][p] -= phi.g[l];
            for (int j = 0; j < 3; ++j) jet.grad[l][j][p] -= phi.h[hessianIndex(j, l)];
        }
        if constexpr (Third) {
            for (int l = 0; l < 3; ++l)
                for (int j = 0; j < 3; ++j)
                    for (int k = j; k < 3; ++k) jet.hess[l][hessianIndex(j, k)][p] -= phi.t[thirdIndex(j, k, l)];
        }
    }
}

}  // namespace detail

/// jet ← jet − (G, ∂G, ∂²G) with G = ∇φ, φ = Σ_i W_i P_i (see above), to the jet's order.
template <class T>
void subtractGauge(PotentialJetBlock<T>& jet, const PositionBlock<T>& x, const std::vector<GaugeExpansion>& gauge,
                   JetOrder order)
{
    if (gauge.empty()) return;
    if (order == JetOrder::Second) {
        detail::subtractGauge<true>(jet, x, gauge);
    } else {
        detail::subtractGauge<false>(jet, x, gauge);
    }
}

}  // namespace windfx
