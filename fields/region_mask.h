#pragma once
// A smooth region m(x): 1 inside a sphere or box, falling to 0 over `falloff` metres outside
// (smootherstep of the distance outside). Used to bound a primitive (ψ' = m ψ): the wind fades
// out smoothly outside the region and stays exactly divergence-free. The box mask is a product
// of one-dimensional masks, so it is smooth everywhere (its corners are rounded by the falloff).
//
// Preset table `bounds` inside any primitive, e.g. [wind.curl_noise.bounds] or
//   [[wind.curl_noise]]
//   bounds = { shape = "sphere", center = [0, 0, 2], radius = 3, falloff = 1 }
// | key       | type   | unit | default   | range | meaning                                  |
// |-----------|--------|------|-----------|-------|------------------------------------------|
// | shape     | string | —    | "sphere"  | sphere, box | region shape                       |
// | center    | vec3   | m    | [0, 0, 0] |       | centre                                   |
// | radius    | number | m    | 1         | ≥ 0   | sphere radius (full strength inside)     |
// | half_size | vec3   | m    | [1, 1, 1] | ≥ 0   | box half extents (full strength inside)  |
// | falloff   | number | m    | 1         | > 0   | width of the fade to zero outside        |
// | center_keys, rotation_keys | keys | s, m, ° | none |  | the region moves and turns (core/motion_track.h) |
#include <cmath>
#include <string>

#include <optional>

#include "core/motion_track.h"
#include "core/vec3.h"
#include "fields/rest_pose.h"
#include "fields/scalar_jet.h"
#include "fields/smooth_step.h"

namespace windfx {

class PresetTable;

struct RegionMaskDef {
    enum class Shape { Sphere, Box } shape = Shape::Sphere;
    Vec3d center{0.0, 0.0, 0.0};    // m
    double radius = 1.0;            // m
    Vec3d halfSize{1.0, 1.0, 1.0};  // m
    double falloff = 1.0;           // m
};

class RegionMask;
/// The region of a `bounds` table, moving when it has keys; throws InputError on a bad key.
RegionMask parseRegionMask(const PresetTable& table);
RegionMaskDef parseRegionMaskDef(const PresetTable& table);

class RegionMask {
public:
    explicit RegionMask(const RegionMaskDef& def, MotionTrack motion = {}) : mDef(def), mMotion(std::move(motion)) {}

    bool moves() const { return mMotion.moves(); }
    const MotionTrack& motion() const { return mMotion; }
    /// The region seen in the ground plane z = h: m'(x) = m(M x), M the mirror (wind_field.h).
    RegionMask mirroredIn(double h) const
    {
        RegionMask image = *this;
        if (moves()) {
            image.mMirror = h;  // mirrored where it is at each time
        } else {
            image.mDef.center.z = 2.0 * h - image.mDef.center.z;
        }
        return image;
    }

    /// m and its derivatives at time `time`: where a moving region is then, mirrored for an image.
    template <class T>
    void evaluateAt(double time, const PositionBlock<T>& x, JetOrder order, ScalarJetBlock<T>& m) const
    {
        if (!moves()) return evaluate(x, order, m);
        const RigidState s = mMotion.at(time);
        bool turned = false;
        for (int a = 0; a < 3; ++a)
            for (int b = 0; b < 3; ++b) turned = turned || s.R[a][b] != (a == b ? 1.0 : 0.0);
        auto atRest = [&](const PositionBlock<T>& rest, JetOrder o, ScalarJetBlock<T>& out) { evaluate(rest, o, out); };
        if (!mMirror) return evaluateInRestPose(s, mMotion.restCentre(), turned, x, order, m, atRest);
        // m(M x): evaluated at the mirrored points, its z derivatives change sign once.
        T z[kJetBlock];
        for (std::size_t p = 0; p < x.count; ++p) z[p] = T(2.0 * *mMirror) - x.z[p];
        evaluateInRestPose(s, mMotion.restCentre(), turned, PositionBlock<T>{x.x, x.y, z, x.count}, order, m, atRest);
        for (std::size_t p = 0; p < x.count; ++p) {
            m.grad[2][p] = -m.grad[2][p];
            m.hess[hessianIndex(0, 2)][p] = -m.hess[hessianIndex(0, 2)][p];
            m.hess[hessianIndex(1, 2)][p] = -m.hess[hessianIndex(1, 2)][p];
        }
    }

    /// m, ∇m and (for JetOrder::Second) ∇²m at the block's points.
    template <class T>
    void evaluate(const PositionBlock<T>& x, JetOrder order, ScalarJetBlock<T>& m) const
    {
        const T cx = T(mDef.center.x), cy = T(mDef.center.y), cz = T(mDef.center.z);
        const T inv = T(1) / T(mDef.falloff);
        for (std::size_t p = 0; p < x.count; ++p) {
            const T d[3] = {x.x[p] - cx, x.y[p] - cy, x.z[p] - cz};
            T value, grad[3], hess[6] = {T(0), T(0), T(0), T(0), T(0), T(0)};
            if (mDef.shape == RegionMaskDef::Shape::Sphere) {
                // m = 1 − S((r − R)/w): ∇m = −S'/w r̂, ∇²m = −S''/w² r̂r̂ᵀ − S'/(w r)(I − r̂r̂ᵀ)
                const T r = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
                const Profile<T> s = smootherstep((r - T(mDef.radius)) * inv);
                value = T(1) - s.f;
                const T safe = r > T(0) ? r : T(1);
                const T n[3] = {d[0] / safe, d[1] / safe, d[2] / safe};
                for (int a = 0; a < 3; ++a) grad[a] = -s.df * inv * n[a];
                if (order == JetOrder::Second) {
                    for (int a = 0; a < 3; ++a) {
                        for (int b = a; b < 3; ++b) {
                            const T nn = n[a] * n[b];
                            hess[hessianIndex(a, b)] =
                                -s.ddf * inv * inv * nn - s.df * inv / safe * ((a == b ? T(1) : T(0)) - nn);
                        }
                    }
                }
            } else {
                // m = Π_a (1 − S((|d_a| − h_a)/w)): a product of 1-D masks.
                Profile<T> f[3];
                for (int a = 0; a < 3; ++a) {
                    const T sign = d[a] < T(0) ? T(-1) : T(1);
                    const Profile<T> s = smootherstep((std::abs(d[a]) - T(mDef.halfSize[a])) * inv);
                    f[a] = {T(1) - s.f, -s.df * inv * sign, -s.ddf * inv * inv};
                }
                value = f[0].f * f[1].f * f[2].f;
                grad[0] = f[0].df * f[1].f * f[2].f;
                grad[1] = f[0].f * f[1].df * f[2].f;
                grad[2] = f[0].f * f[1].f * f[2].df;
                if (order == JetOrder::Second) {
                    hess[0] = f[0].ddf * f[1].f * f[2].f;
                    hess[1] = f[0].f * f[1].ddf * f[2].f;
                    hess[2] = f[0].f * f[1].f * f[2].ddf;
                    hess[3] = f[0].df * f[1].df * f[2].f;
                    hess[4] = f[0].df * f[1].f * f[2].df;
                    hess[5] = f[0].f * f[1].df * f[2].df;
                }
            }
            m.value[p] = value;
            for (int a = 0; a < 3; ++a) m.grad[a][p] = grad[a];
            for (int s = 0; s < 6; ++s) m.hess[s][p] = hess[s];
        }
    }

    const RegionMaskDef& def() const { return mDef; }
    std::string describe() const;

private:
    RegionMaskDef mDef;
    MotionTrack mMotion;
    std::optional<double> mMirror;  // an image's ground height, for a moving region
};

}  // namespace windfx
