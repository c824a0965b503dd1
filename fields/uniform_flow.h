#pragma once
// Uniform flow: the same wind velocity U(t) everywhere, from the potential ψ = ½ U × (x − o)
// (∇×(½ U×(x − o)) = U for any origin o). The origin does not change the free wind, but
// obstacles multiply ψ by their ramp: the gauge field re-centres it on each obstacle
// (obstacle_gauge.h). Over a ground WindField drops U's vertical part and takes the potential
// ψ = (z − h) U × ẑ, zero on the ground wherever the scene is (wind_field.h).
//
// Gusts vary U smoothly in time with two channels of 1-D noise n₁, n₂ ∈ [−1, 1] of period T:
//   U(t) = (1 + strength · n₁(t/T)) · R_z(angle · n₂(t/T)) U₀
// (R_z turns about the vertical). U(t) is the same everywhere, so the wind stays exactly
// divergence-free at every instant.
//
// Preset table [[wind.uniform]]
// | key           | type    | unit | default   | range      | meaning                              |
// |---------------|---------|------|-----------|------------|--------------------------------------|
// | velocity      | vec3    | m/s  | [1, 0, 0] |            | the mean wind U₀                     |
// | gust_strength | number  | —    | 0         | [0, 1]     | relative speed variation             |
// | gust_angle    | number  | deg  | 0         | [0, 180]   | direction variation about z          |
// | gust_period   | number  | s    | 3         | > 0        | time scale of the gusts              |
// | gust_seed     | integer | —    | 0         | [0, 2³²)   | picks the gust sequence              |
//
//   [[wind.uniform]]
//   velocity = [2.0, 0.0, 0.3]
//   gust_strength = 0.3
//   gust_angle = 15
#include <cstdint>
#include <string>

#include "core/vec3.h"
#include "fields/potential_jet.h"

namespace windfx {

class PresetTable;

struct UniformFlowDef {
    Vec3d velocity{1.0, 0.0, 0.0};  // m/s
    double gustStrength = 0.0;      // fraction of the speed
    double gustAngle = 0.0;         // degrees
    double gustPeriod = 3.0;        // s
    std::uint32_t gustSeed = 0;
};

UniformFlowDef parseUniformFlowDef(const PresetTable& table);

class UniformFlow {
public:
    explicit UniformFlow(const UniformFlowDef& def) : mDef(def) {}

    /// The wind at time t, U(t).
    Vec3d velocityAt(double time) const;

    /// The point o of ψ = ½ U × (x − o).
    void setGaugeOrigin(const Vec3d& origin) { mOrigin = origin; }
    const Vec3d& gaugeOrigin() const { return mOrigin; }

    /// Over a ground plane z = h a horizontal breeze takes the potential ψ = (z − h) U × ẑ
    /// instead: zero on the ground and the same at every horizontal position, so where the
    /// scene sits does not matter to the ground's ramp (wind_field.h). U must be horizontal.
    void setGroundGauge(double height) { mGroundHeight = height, mOnGround = true; }
    bool onGround() const { return mOnGround; }
    double groundHeight() const { return mGroundHeight; }

    /// Adds ψ = ½ U × (x − o) (or (z − h) U × ẑ) and its derivatives for the block's points (the
    /// Hessians are zero).
    template <JetOrder Order, class T>
    void accumulate(const PositionBlock<T>& x, double time, PotentialJetBlock<T>& jet) const
    {
        const Vec3d U = velocityAt(time);
        if (mOnGround) {
            // ψ = (z − h)(U_y, −U_x, 0): ∂_z ψ_x = U_y, ∂_z ψ_y = −U_x.
            const T ux = T(U.x), uy = T(U.y), h = T(mGroundHeight);
            for (std::size_t p = 0; p < x.count; ++p) {
                const T height = x.z[p] - h;
                jet.psi[0][p] += uy * height;
                jet.psi[1][p] -= ux * height;
                jet.grad[0][2][p] += uy;
                jet.grad[1][2][p] -= ux;
            }
            return;
        }
        const T ux = T(U.x) * T(0.5), uy = T(U.y) * T(0.5), uz = T(U.z) * T(0.5);
        const T ox = T(mOrigin.x), oy = T(mOrigin.y), oz = T(mOrigin.z);
        for (std::size_t p = 0; p < x.count; ++p) {
            const T rx = x.x[p] - ox, ry = x.y[p] - oy, rz = x.z[p] - oz;
            jet.psi[0][p] += uy * rz - uz * ry;
            jet.psi[1][p] += uz * rx - ux * rz;
            jet.psi[2][p] += ux * ry - uy * rx;
            jet.grad[0][1][p] -= uz;
            jet.grad[0][2][p] += uy;
            jet.grad[1][0][p] += uz;
            jet.grad[1][2][p] -= ux;
            jet.grad[2][0][p] -= uy;
            jet.grad[2][1][p] += ux;
        }
    }

    const UniformFlowDef& def() const { return mDef; }
    std::string describe() const;

private:
    UniformFlowDef mDef;
    Vec3d mOrigin{0.0, 0.0, 0.0};
    double mGroundHeight = 0.0;
    bool mOnGround = false;
};

}  // namespace windfx
