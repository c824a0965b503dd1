#pragma once
// A vortex ring: a vortex tube bent into a circle of radius R about an axis, pushing air
// through its middle along the axis (for positive speed) and back round the outside.
//
// A closed-form potential with a finite core and a decaying far field: ψ = (a × y) G with
//   G = Φ(q) / R,   Φ(q) = −Γ/(4π) ln((r_c² + q) / (R² + q)),   q = (ρ² − R²)²/(4R²) + s².
// Near the core circle, (a × y) ≈ R e_θ and q ≈ (distance to the core)², so ψ ≈ e_θ Φ is a
// Kaufmann–Scully line vortex along the ring whose swirl peaks near `speed` at r_c (the ring's
// own flow through its middle adds to it on the inner side and takes from it on the outer);
// the R² + q term removes the logarithm's growth so the induced flow decays far from the ring. q is a
// polynomial in ρ², so ψ is smooth on the axis too. Γ = 4π r_c · speed.
//
// Preset table [[wind.vortex_ring]]
// | key         | type   | unit | default   | range  | meaning                                      |
// |-------------|--------|------|-----------|--------|----------------------------------------------|
// | center      | vec3   | m    | [0, 0, 0] |        | centre of the ring                           |
// | axis        | vec3   | —    | [0, 0, 1] | ≠ 0    | the ring's normal; air goes through along it |
// | radius      | number | m    | 1.0       | > 0    | ring radius R                                |
// | core_radius | number | m    | 0.25      | > 0    | core radius r_c                              |
// | speed       | number | m/s  | 2.0       | finite | peak swirl speed round the core              |
//
//   [[wind.vortex_ring]]
//   center = [0, 0, 2]
//   radius = 1.2
//   speed = 3
#include <string>

#include "fields/axisymmetric_potential.h"

namespace windfx {

class PresetTable;

struct VortexRingDef {
    Axis axis;
    double radius = 1.0;       // m
    double coreRadius = 0.25;  // m
    double speed = 2.0;        // m/s
};

VortexRingDef parseVortexRingDef(const PresetTable& table);

class VortexRing {
public:
    explicit VortexRing(const VortexRingDef& def) : mDef(def) {}

    template <JetOrder Order, class T>
    void accumulate(const PositionBlock<T>& x, double /*time*/, PotentialJetBlock<T>& jet) const
    {
        const T k = T(mDef.coreRadius * mDef.speed);  // Γ/(4π)
        const T R = T(mDef.radius), R2 = R * R, rc2 = T(mDef.coreRadius * mDef.coreRadius);
        accumulateAxisymmetric<Order, false, true>(
            x, mDef.axis,
            [&](T w, T s, AxialProfile<T>&, AxialProfile<T>& G) {
                const T e = w - R2;
                const T q = e * e / (T(4) * R2) + s * s;
                const T qw = e / (T(2) * R2), qs = T(2) * s, qww = T(1) / (T(2) * R2), qss = T(2);
                const T a = rc2 + q, b = R2 + q;
                const T phi = -k * (std::log(a) - std::log(b));
                const T d1 = -k * (T(1) / a - T(1) / b);
                const T d2 = -k * (T(1) / (b * b) - T(1) / (a * a));
                G = {phi / R,          d1 * qw / R,
                     d1 * qs / R,      (d2 * qw * qw + d1 * qww) / R,
                     d2 * qw * qs / R, (d2 * qs * qs + d1 * qss) / R};
            },
            jet);
    }

    const VortexRingDef& def() const { return mDef; }
    std::string describe() const;

private:
    VortexRingDef mDef;
};

}  // namespace windfx
