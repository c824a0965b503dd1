#pragma once
// A straight vortex about an axis with a finite Kaufmann–Scully core: tangential speed
// v(ρ) = 2 v_c r_c ρ / (r_c² + ρ²), which peaks at `speed` v_c at ρ = r_c and decays as 1/ρ,
// optionally fading along the axis as g(s) = exp(−s²/L²). The potential is ψ = a Φ(ρ²) g(s)
// (axisymmetric_potential.h); u = g ∇Φ × a is pure swirl, so the fade does not add any
// radial or axial flow. Positive speed turns right-handed about the axis. Over a ground the
// profile also carries the ground's cut τ(s) (axisymmetric_potential.h, wind_field.h).
//
// Preset table [[wind.vortex]]
// | key         | type   | unit | default   | range   | meaning                                     |
// |-------------|--------|------|-----------|---------|---------------------------------------------|
// | center      | vec3   | m    | [0, 0, 0] |         | a point on the axis                         |
// | axis        | vec3   | —    | [0, 0, 1] | ≠ 0     | axis direction (normalised)                 |
// | speed       | number | m/s  | 2.0       | finite  | peak tangential speed, at the core radius   |
// | core_radius | number | m    | 0.5       | > 0     | radius of the core                          |
// | length      | number | m    | 0         | ≥ 0     | axial fade length L; 0 = infinite vortex    |
//
//   [[wind.vortex]]
//   center = [3, 0, 0]
//   speed = 2.5
//   core_radius = 0.6
#include <optional>
#include <string>
#include <type_traits>

#include "fields/axisymmetric_potential.h"
#include "fields/simd_kernels.h"

namespace windfx {

class PresetTable;

struct LineVortexDef {
    Axis axis;
    double speed = 2.0;       // m/s at the core radius
    double coreRadius = 0.5;  // m
    double length = 0.0;      // m; 0 = no axial fade
};

LineVortexDef parseLineVortexDef(const PresetTable& table);

class LineVortex {
public:
    explicit LineVortex(const LineVortexDef& def) : mDef(def) {}

    template <JetOrder Order, class T>
    void accumulate(const PositionBlock<T>& x, double time, PotentialJetBlock<T>& jet) const
    {
        accumulateOne<Order>(x, mDef.axis, mDef.speed, jet);
        // The ground's image (wind_field.h): −M ψ(M x), the vortex about the mirrored axis
        // turning the other way, with the same cut τ(s) (s(M x) about the axis is s(x) about its
        // mirror). A horizontal vortex's image shares s and the fade, a vertical one's ρ and Φ,
        // and the float kernel takes both in one pass (accumulateOne); any other is a second pass.
        if (mImage && !(Order == JetOrder::First && std::is_same_v<T, float> && (horizontal() || vertical())))
            accumulateOne<Order>(x, mirroredAxis(mDef.axis, *mImage), -mDef.speed, jet);
        (void)time;
    }

    const LineVortexDef& def() const { return mDef; }
    std::string describe() const;

    /// Keeps the part on one side of a plane (axisymmetric_potential.h), for the ground's images.
    void setCut(const AxialCut& cut) { mCut = cut; }
    const AxialCut& cut() const { return mCut; }
    /// Adds the vortex's mirror image in the ground plane z = height.
    void setGroundImage(double height) { mImage = height; }
    bool hasGroundImage() const { return mImage.has_value(); }

private:
    bool horizontal() const { return mDef.axis.direction.z == 0.0; }
    bool vertical() const { return mDef.axis.direction.x == 0.0 && mDef.axis.direction.y == 0.0; }

    template <JetOrder Order, class T>
    void accumulateOne(const PositionBlock<T>& x, const Axis& axis, double speed, PotentialJetBlock<T>& jet) const
    {
        const T circulation = T(4 * 3.14159265358979323846 * mDef.coreRadius * speed);
        const T rc = T(mDef.coreRadius);
        const T invL2 = mDef.length > 0 ? T(1) / T(mDef.length * mDef.length) : T(0);
        constexpr bool kernelPath = Order == JetOrder::First && std::is_same_v<T, float>;
        const bool fusedVertical = kernelPath && mImage && vertical();
        // τ = 0 at every point (a horizontal fused image shares τ; a vertical one's is the
        // kernel's to skip): it would add exact zeros.
        if (mCut.active && !fusedVertical && mCut.cutsAway(axis, x)) return;
        if constexpr (kernelPath) {
            // Advection's case: the SIMD kernel, the same function in float (simd_kernels.h).
            const Vec3d& c = axis.center;
            const Vec3d& a = axis.direction;
            using Image = LineVortexKernel::Image;
            const Image image = !mImage        ? Image::None
                                : horizontal() ? Image::Horizontal
                                : vertical()   ? Image::Vertical
                                               : Image::None;
            const LineVortexKernel kernel{{float(c.x), float(c.y), float(c.z)},
                                          {float(a.x), float(a.y), float(a.z)},
                                          circulation / float(4 * 3.14159265358979323846),
                                          rc * rc,
                                          invL2,
                                          mCut.active ? 1u : 0u,
                                          float(mCut.offset),
                                          float(mCut.slope),
                                          image,
                                          image == Image::Horizontal ? float(2.0 * *mImage - c.z) : 0.0f,
                                          image == Image::Vertical ? float(2.0 * (c.z - *mImage) * a.z) : 0.0f};
            simdKernels().lineVortexFirst(kernel, firstJetBlock(x, jet));
            return;
        }
        accumulateAxisymmetric<Order, true, false>(
            x, axis,
            [&](T w, T s, AxialProfile<T>& F, AxialProfile<T>&) {
                T phi, phiW, phiWW;
                kaufmannScully(w, circulation, rc, phi, phiW, phiWW);
                const T fade = std::exp(-s * s * invL2);
                const T fadeS = T(-2) * s * invL2 * fade;
                const T fadeSS = (T(4) * s * s * invL2 * invL2 - T(2) * invL2) * fade;
                T tau, tauS, tauSS;
                mCut.evaluate(s, tau, tauS, tauSS);
                // g = fade · τ (τ = 1 without a cut)
                const T g = fade * tau, gs = fadeS * tau + fade * tauS;
                const T gss = fadeSS * tau + T(2) * fadeS * tauS + fade * tauSS;
                F = {phi * g, phiW * g, phi * gs, phiWW * g, phiW * gs, phi * gss};
            },
            jet);
    }

    LineVortexDef mDef;
    AxialCut mCut;
    std::optional<double> mImage;  // the ground's height, when the vortex has its image
};

}  // namespace windfx
