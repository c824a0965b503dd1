#pragma once
// Vector potentials symmetric about an axis: with y = x − c, a unit axis a, the height
// s = a·y and the squared distance from the axis w = |y|² − s²,
//
//   ψ = a F(w, s) + (a × y) G(w, s).
//
// F makes swirl about the axis (u = ∇F × a), G makes flow in the planes through the axis
// (updrafts, the flow through a vortex ring). Line vortices, vortex rings and dust devils are
// all this form with different profiles F and G; this file turns the profiles' partial
// derivatives into the potential jet, in world coordinates, so no frame rotation is needed:
//   ∇w = 2(y − s a), ∇²w = 2(I − a aᵀ), ∇s = a, ∇²s = 0,
//   ∂_j(a × y)_l = C_lj = ε_lmj a_m  (constant),
//   ∂_jψ_l     = a_l ∂_jF + C_lj G + (a×y)_l ∂_jG,
//   ∂_j∂_kψ_l  = a_l ∂_j∂_kF + C_lj ∂_kG + C_lk ∂_jG + (a×y)_l ∂_j∂_kG.
#include <cmath>

#include "core/vec3.h"
#include "fields/potential_jet.h"

namespace windfx {

/// A profile f(w, s) and its partial derivatives.
template <class T>
struct AxialProfile {
    T v = T(0), w = T(0), s = T(0), ww = T(0), ws = T(0), ss = T(0);
};

class PresetTable;

/// The axis of a primitive: its centre and unit direction.
struct Axis {
    Vec3d center{0.0, 0.0, 0.0};
    Vec3d direction{0.0, 0.0, 1.0};  // unit
};

/// Reads `center` and `axis` (normalised; a zero axis is an error).
Axis parseAxis(const PresetTable& table);

/// The axis mirrored in the horizontal plane z = height.
Axis mirroredAxis(const Axis& axis, double height);

/// The part of a column or vortex on one side of a plane along its axis, for the ground's
/// images (wind_field.h): the axial profile is multiplied by τ(s) = T(offset + slope · s) with
/// T(ζ) = smootherstep((ζ + 1)/2) — 0 for ζ ≤ −1, 1 for ζ ≥ 1, and T(−ζ) = 1 − T(ζ), so a column
/// standing across the ground and its image add up to the column itself. τ depends on s alone,
/// so the swirl it scales stays pure swirl (u = τ g ∇Φ × a) and the potential stays a potential.
struct AxialCut {
    bool active = false;
    double offset = 0.0;  // the axis centre's signed height above the plane, in cut widths
    double slope = 0.0;   // the axis' signed climb per metre of s, in cut widths

    /// τ, dτ/ds, d²τ/ds² at s.
    template <class T>
    void evaluate(T s, T& tau, T& tauS, T& tauSS) const
    {
        if (!active) {
            tau = T(1), tauS = T(0), tauSS = T(0);
            return;
        }
        const T t = (T(offset) + T(slope) * s + T(1)) * T(0.5);
        if (t <= T(0) || t >= T(1)) {
            tau = t <= T(0) ? T(0) : T(1), tauS = T(0), tauSS = T(0);
            return;
        }
        const T q = t * (T(1) - t);
        tau = t * t * t * (t * (t * T(6) - T(15)) + T(10));
        tauS = T(30) * q * q * T(0.5) * T(slope);
        tauSS = T(60) * q * (T(1) - T(2) * t) * T(0.25) * T(slope) * T(slope);
    }

    /// Whether τ = 0 at every point of the block (an image whose cut part lies wholly on the
    /// far side): the primitive would add exact zeros there, so it can be skipped exactly. The
    /// margin keeps the answer the same as the kernels' own clamp, whatever their rounding, so a
    /// point's wind never depends on the block it was sampled in.
    template <class T>
    bool cutsAway(const Axis& axis, const PositionBlock<T>& x) const
    {
        const T a[3] = {T(axis.direction.x), T(axis.direction.y), T(axis.direction.z)};
        const T c[3] = {T(axis.center.x), T(axis.center.y), T(axis.center.z)};
        for (std::size_t p = 0; p < x.count; ++p) {
            const T s = a[0] * (x.x[p] - c[0]) + a[1] * (x.y[p] - c[1]) + a[2] * (x.z[p] - c[2]);
            if ((T(offset) + T(slope) * s + T(1)) * T(0.5) > T(-1e-3)) return false;
        }
        return true;
    }
};

/// The cut keeping the part of `axis` above z = height (sign +1) or below it (sign −1), fading
/// over ± width about the plane.
AxialCut groundCut(const Axis& axis, double height, double width, double sign);

/// Adds ψ = a F + (a×y) G for every point of the block. `profiles(w, s, F, G)` fills both
/// profiles; with `hasSwirl`/`hasPoloidal` false the corresponding part is skipped.
template <JetOrder Order, bool hasSwirl, bool hasPoloidal, class T, class Profiles>
void accumulateAxisymmetric(const PositionBlock<T>& x, const Axis& axis, const Profiles& profiles,
                            PotentialJetBlock<T>& jet)
{
    const T a[3] = {T(axis.direction.x), T(axis.direction.y), T(axis.direction.z)};
    const T c[3] = {T(axis.center.x), T(axis.center.y), T(axis.center.z)};
    // C_lj = ε_lmj a_m: the matrix of y ↦ a × y.
    const T C[3][3] = {{T(0), -a[2], a[1]}, {a[2], T(0), -a[0]}, {-a[1], a[0], T(0)}};
    for (std::size_t p = 0; p < x.count; ++p) {
        const T y[3] = {x.x[p] - c[0], x.y[p] - c[1], x.z[p] - c[2]};
        const T s = a[0] * y[0] + a[1] * y[1] + a[2] * y[2];
        const T perp[3] = {y[0] - s * a[0], y[1] - s * a[1], y[2] - s * a[2]};
        const T w = perp[0] * perp[0] + perp[1] * perp[1] + perp[2] * perp[2];
        AxialProfile<T> F, G;
        profiles(w, s, F, G);
        const T dw[3] = {T(2) * perp[0], T(2) * perp[1], T(2) * perp[2]};
        // ∂_j f = f_w ∂_j w + f_s a_j
        T dF[3], dG[3];
        for (int j = 0; j < 3; ++j) {
            dF[j] = F.w * dw[j] + F.s * a[j];
            dG[j] = G.w * dw[j] + G.s * a[j];
        }
        const T V[3] = {a[1] * y[2] - a[2] * y[1], a[2] * y[0] - a[0] * y[2], a[0] * y[1] - a[1] * y[0]};
        for (int l = 0; l < 3; ++l) {
            T psi = T(0);
            if constexpr (hasSwirl) psi += a[l] * F.v;
            if constexpr (hasPoloidal) psi += V[l] * G.v;
            jet.psi[l][p] += psi;
            for (int j = 0; j < 3; ++j) {
                T g = T(0);
                if constexpr (hasSwirl) g += a[l] * dF[j];
                if constexpr (hasPoloidal) g += C[l][j] * G.v + V[l] * dG[j];
                jet.grad[l][j][p] += g;
            }
        }
        if constexpr (Order == JetOrder::Second) {
            for (int j = 0; j < 3; ++j) {
                for (int k = j; k < 3; ++k) {
                    // ∂_j∂_k f = f_ww ∂_jw ∂_kw + f_ws (∂_jw a_k + a_j ∂_kw) + f_ss a_j a_k + f_w ∂_j∂_kw
                    const T ddw = T(2) * ((j == k ? T(1) : T(0)) - a[j] * a[k]);
                    const T mixed = dw[j] * a[k] + a[j] * dw[k];
                    const T ddF = F.ww * dw[j] * dw[k] + F.ws * mixed + F.ss * a[j] * a[k] + F.w * ddw;
                    const T ddG = G.ww * dw[j] * dw[k] + G.ws * mixed + G.ss * a[j] * a[k] + G.w * ddw;
                    const int h = hessianIndex(j, k);
                    for (int l = 0; l < 3; ++l) {
                        T value = T(0);
                        if constexpr (hasSwirl) value += a[l] * ddF;
                        if constexpr (hasPoloidal) value += C[l][j] * dG[k] + C[l][k] * dG[j] + V[l] * ddG;
                        jet.hess[l][h][p] += value;
                    }
                }
            }
        }
    }
}

/// Kaufmann–Scully swirl as a function of w = ρ²: Φ(w) = −Γ/(4π) ln(r_c² + w), so that
/// u = ∇Φ × a has the tangential speed v(ρ) = Γ/(2π) ρ/(r_c² + ρ²), largest (Γ/(4π r_c)) at
/// ρ = r_c. Returns Φ, Φ_w, Φ_ww.
template <class T>
inline void kaufmannScully(T w, T circulation, T coreRadius, T& phi, T& phiW, T& phiWW)
{
    const T k = circulation / T(4 * 3.14159265358979323846);
    const T q = coreRadius * coreRadius + w;
    phi = -k * std::log(q);
    phiW = -k / q;
    phiWW = k / (q * q);
}

}  // namespace windfx
