#pragma once
// The dust particle kind: second-order and light,
//     a = g + D (u(x, t) − v) − c |v − u| (v − u) + forces (engine/sim/particles/forces.h):
// gravity, a linear drag towards the wind, D = drag coefficient / mass (1/s), an optional
// quadratic wind-relative drag c (1/m), and the preset's attractors and springs. Dust at rest
// falls towards the settling speed relative to the air (|g|/D linear, √(|g|/c) quadratic only);
// a large D makes the velocity equation stiff, which is what the implicit schemes are for (the
// default, staggered-implicit-explicit, solves the velocity in closed form while a is linear in
// v, that is while c = 0; with c > 0 its velocity solves iterate Newton).
//
// With w = v − u the quadratic drag's Jacobians are
//     ∂a/∂v = −c (|w| I + w wᵀ/|w|)   (→ 0 at w = 0),   ∂a/∂x = c (|w| I + w wᵀ/|w|) ∂u/∂x,
// whose largest rate is 2c|w| (along w): the step controller's damping is D + 2c·max|w|, with
// |w| sampled at the step's start (beginStep samples the wind at the particles when c > 0: the
// field has no cheap bound on |u|, and a bound from max|v| + max|u| would overstate the rate of
// dust that already rides the wind).
//
// Preset table [dust]
// | key               | type   | unit | default                       | range     | meaning                      |
// |-------------------|--------|------|-------------------------------|-----------|------------------------------|
// | integrator        | string | —    | "staggered-implicit-explicit" | see below | second-order scheme          |
// | newmark_beta      | number | —    | 0.25                          | [0, 0.5]  | β of integrator = "newmark"  |
// | newmark_gamma     | number | —    | 0.5                           | [0, 1]    | γ of integrator = "newmark"  |
// | allow_unstable    | bool   | —    | false                         |           | permit common-explicit       |
// | drag              | number | 1/s  | 20                            | [0, 1e6]  | D: drag rate towards the wind|
// | quadratic_drag    | number | 1/m  | 0                             | [0, 1e4]  | c: a += −c|v−u|(v−u)         |
// | gravity           | vec3   | m/s² | [0, 0, -9.81]                 | finite    | gravitational acceleration   |
// | newton_tolerance  | number | —    | 1e-4                          | [1e-12, 0.1] | implicit solves: relative velocity change to stop |
// | newton_iterations | integer| —    | 8                             | [1, 100]  | implicit solves: iteration cap|
// | brownian          | number | m/s/√s | 0                           | [0, 1e3]  | σ of a random velocity jitter |
// | collision, restitution, friction: engine/sim/particles/collisions.h (dust bounces with 0.2 and 0.4)             |
//
// Brownian jitter: after each step v += σ √Δt ξ, ξ a standard normal 3-vector drawn from the
// counter-based generator keyed on (seed, step number, particle id): the same run gives the same
// jitter on any number of threads. With drag it is an Ornstein–Uhlenbeck velocity whose variance
// per axis settles at σ²/(2D).
#include <cstddef>

#include "core/vec3.h"
#include "engine/sim/kinds/kind_integrator.h"
#include "engine/sim/kinds/second_order_kind.h"
#include "engine/sim/particles/collisions.h"
#include "engine/sim/particles/forces.h"
#include "engine/sim/schemes/acceleration_model.h"
#include "engine/sim/schemes/implicit_solve.h"
#include "engine/sim/schemes/second_order_scheme.h"
#include "fields/wind_field.h"

namespace windfx {

struct DustDef {
    SecondOrderMethod method{SecondOrderScheme::StaggeredImplicitExplicit, {}};
    bool allowUnstable = false;
    double drag = 20.0;              // 1/s
    double quadraticDrag = 0.0;      // c, 1/m
    Vec3d gravity{0.0, 0.0, -9.81};  // m/s²
    NewtonSettings newton{1e-4, 8};
    CollisionDef collision{CollisionResponse::Bounce, 0.2, 0.4};
    double brownian = 0.0;  // m/s/√s
};

/// a = g + D (u(x, t) − v) − c|w|w + forces for a batch, with its exact Jacobians (w = v − u).
/// Instantiated for float (the kind) and double (tests).
class DustAcceleration {
public:
    DustAcceleration(const WindField& wind, const DustDef& def, ForcesDef forces = {});

    bool linearInVelocity() const { return mQuadraticDrag == 0.0; }
    template <class T>
    void accelerate(double t, std::size_t first, Vec3Span<const T> x, Vec3Span<const T> v, Vec3Span<T> a,
                    AccelerationJacobians<T> jacobians) const;

    double drag() const { return mDrag; }
    double quadraticDrag() const { return mQuadraticDrag; }
    const WindField& wind() const { return mWind; }
    const Forces& forces() const { return mForces; }
    /// The emitter column, partner map and snapshot the forces read; set before every pass.
    void setForceInputs(const ForceInputs& inputs) { mForceInputs = inputs; }

private:
    const WindField& mWind;
    double mDrag;           // 1/s
    double mQuadraticDrag;  // 1/m
    Vec3d mGravity;         // m/s²
    Forces mForces;
    ForceInputs mForceInputs;
};

class DustIntegrator final : public SecondOrderKind<DustAcceleration> {
public:
    DustIntegrator(const DustDef& def, const WindField& wind, std::uint64_t seed = 0, ForcesDef forces = {});

    SchemeLimits schemeLimits() const override { return mLimits; }
    StepLimits beginStep(ParticleSet& particles, double t) override;
    void step(ParticleSet& particles, const Step& step) override;
    void stepRecordingStart(ParticleSet& particles, const Step& step, Vec3Span<float> start) override;
    void stepNewborns(ParticleSet& particles, std::size_t first, const float* durations, double time) override;

protected:
    void saveKindState(std::vector<std::uint64_t>& words) const override { words.push_back(mSteps); }
    bool restoreKindState(std::span<const std::uint64_t> words) override
    {
        if (words.size() != 1) return false;
        mSteps = words[0];
        return true;
    }

private:
    void jitter(ParticleSet& particles, double dt);
    /// The largest |v − u| over the particles at time t.
    double largestRelativeSpeed(const ParticleSet& particles, double t) const;

    DustDef mDef;
    SchemeLimits mLimits;
    std::uint64_t mSeed;
    std::uint64_t mSteps = 0;  // steps taken: part of the jitter's random key
};

}  // namespace windfx
