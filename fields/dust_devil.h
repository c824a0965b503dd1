#pragma once
// A dust devil: a column of swirl with an updraft in its core, from the ground (the base
// centre) up to `height`. Both parts share the vertical profile h(s) = 64 t³(1 − t)³,
// t = s / height (zero below the base and above the top, peak 1 at mid-height, C²):
//   swirl    ψ_s = a Φ(ρ²) h(s)                     Kaufmann–Scully, peak `swirl_speed` at r_c
//   updraft  ψ_u = (a × y) (W/2) exp(−ρ²/r_c²) h(s)
// With u = ∇×((a×y) G) = a (2G + 2ρ² G_w) − G_s y⊥, the updraft rises as
// W h e^{−ρ²/r_c²}(1 − ρ²/r_c²): W on the axis at mid-height, sinking gently outside r_c, and
// moves radially as −(W/2) e^{−ρ²/r_c²} h' ρ: drawn in at the bottom, where h grows, and thrown
// out at the top, where it falls. The whole column is exactly divergence-free. Over a ground h
// also carries the ground's cut τ(s) (axisymmetric_potential.h, wind_field.h).
//
// Preset table [[wind.dust_devil]]
// | key           | type   | unit | default   | range  | meaning                                  |
// |---------------|--------|------|-----------|--------|------------------------------------------|
// | center        | vec3   | m    | [0, 0, 0] |        | centre of the base                       |
// | axis          | vec3   | —    | [0, 0, 1] | ≠ 0    | the column's direction (up)              |
// | height        | number | m    | 6.0       | > 0    | height of the column                     |
// | core_radius   | number | m    | 0.6       | > 0    | core radius                              |
// | swirl_speed   | number | m/s  | 4.0       | finite | peak swirl speed, at the core radius     |
// | updraft_speed | number | m/s  | 2.0       | finite | rise speed on the axis at mid-height     |
#include <string>

#include "fields/axisymmetric_potential.h"

namespace windfx {

class PresetTable;

struct DustDevilDef {
    Axis axis;
    double height = 6.0;        // m
    double coreRadius = 0.6;    // m
    double swirlSpeed = 4.0;    // m/s
    double updraftSpeed = 2.0;  // m/s
};

DustDevilDef parseDustDevilDef(const PresetTable& table);

class DustDevil {
public:
    explicit DustDevil(const DustDevilDef& def) : mDef(def) {}

    template <JetOrder Order, class T>
    void accumulate(const PositionBlock<T>& x, double /*time*/, PotentialJetBlock<T>& jet) const
    {
        const T circulation = T(4 * 3.14159265358979323846 * mDef.coreRadius * mDef.swirlSpeed);
        const T rc = T(mDef.coreRadius), invRc2 = T(1) / (rc * rc);
        const T invH = T(1) / T(mDef.height), halfW = T(0.5 * mDef.updraftSpeed);
        if (mCut.active && mCut.cutsAway(mDef.axis, x)) return;  // τ = 0 everywhere: exact zeros
        accumulateAxisymmetric<Order, true, true>(
            x, mDef.axis,
            [&](T w, T s, AxialProfile<T>& F, AxialProfile<T>& G) {
                const T t = s * invH;
                T h = T(0), hs = T(0), hss = T(0);
                if (t > T(0) && t < T(1)) {
                    const T u = T(1) - t;
                    const T column = T(64) * t * t * t * u * u * u;
                    const T columnS = T(192) * t * t * u * u * (T(1) - T(2) * t) * invH;
                    const T columnSS = T(384) * t * u * ((T(1) - T(2) * t) * (T(1) - T(2) * t) - t * u) * invH * invH;
                    T tau, tauS, tauSS;
                    mCut.evaluate(s, tau, tauS, tauSS);
                    // h = column · τ (τ = 1 without a cut)
                    h = column * tau;
                    hs = columnS * tau + column * tauS;
                    hss = columnSS * tau + T(2) * columnS * tauS + column * tauSS;
                }
                T phi, phiW, phiWW;
                kaufmannScully(w, circulation, rc, phi, phiW, phiWW);
                F = {phi * h, phiW * h, phi * hs, phiWW * h, phiW * hs, phi * hss};
                const T e = halfW * std::exp(-w * invRc2);
                G = {e * h, -e * h * invRc2, e * hs, e * h * invRc2 * invRc2, -e * hs * invRc2, e * hss};
            },
            jet);
    }

    const DustDevilDef& def() const { return mDef; }
    std::string describe() const;

    /// Keeps the part on one side of a plane (axisymmetric_potential.h), for the ground's images.
    void setCut(const AxialCut& cut) { mCut = cut; }
    const AxialCut& cut() const { return mCut; }

private:
    DustDevilDef mDef;
    AxialCut mCut;
};

}  // namespace windfx
