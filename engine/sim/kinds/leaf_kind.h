#pragma once
// The leaves kind: second-order and heavier than dust, with an orientation q (`orient`) and an
// angular velocity ω (`w`). A leaf is a thin disc of diameter ℓ (`size`) and mass m; its normal n
// is the body z axis. With w = u − v the air's velocity relative to the leaf, ŵ = w/|w|,
// c = n·ŵ, k = ρ_air (πℓ²/4) / (2m) (1/m) and ω_t = ω − (ω·n)n its tumbling part:
//
//   a = g + k C_D max(|c|, f) |w| w           drag ∝ the cross-section facing the wind, floor f
//         + k C_L |w|² c (n − c ŵ)            lift of the plate's normal force (∝ sin 2α)
//         − k C_R ℓ ω_t × w                   rotational lift ∝ ω × v (Pesavento & Wang 2004)
//   dω/dt = 16 k C_m |w|² c (n × ŵ) / ℓ       the centre of pressure ahead of the centre turns
//         − D_ω (ω − ½ ∇×u)                   the leaf broadside; damping towards the air's spin
//
// The translational part is the AccelerationModel every second-order scheme runs (with exact
// ∂a/∂v and ∂a/∂x for the implicit ones). The rotation is advanced first in each step, from the
// state at its start, by symplectic Euler with the damping implicit (unconditionally stable in
// D_ω): ω ← (ω + h(τ + D_ω Ω_air)) / (1 + h D_ω), q ← exp(½hω) q. The broadside torque acts like
// a spring of stiffness 16 k C_m |w|²/ℓ on the pitch angle, which the step controller is told,
// with the spring limit of symplectic Euler (Δt√K < 2) whatever the translational scheme.
// With the defaults (a 1 g leaf 8 cm across) the quasi-steady model flutters: dropped in still air
// most leaves swing through ±65° in a spiral, some tumble and glide away, all falling at about
// 1.7 m/s, their speed between the broadside and edge-on terminal speeds √(g/(k C_D)) = 1.63 m/s
// and √(g/(k C_D f)) = 5.2 m/s. Less angular damping tumbles more (below about 5 1/s, all do),
// more damping steadies the fall.
//
// Preset table [leaves]
// | key               | type   | unit  | default                      | range        | meaning                         |
// |-------------------|--------|-------|------------------------------|--------------|---------------------------------|
// | integrator        | string | —     | "staggered-symplectic-euler" | see [dust]   | second-order scheme             |
// | newmark_beta, newmark_gamma, allow_unstable, newton_tolerance, newton_iterations: as in [dust]      |
// | mass              | number | kg    | 0.001                        | (0, 10]      | m                               |
// | size              | number | m     | 0.08                         | (0, 10]      | ℓ: diameter of the disc         |
// | air_density       | number | kg/m³ | 1.225                        | [0, 100]     | ρ_air                           |
// | drag_coefficient  | number | —     | 1.2                          | [0, 100]     | C_D broadside                   |
// | edge_drag         | number | —     | 0.1                          | [0, 1]       | f: drag left edge-on            |
// | lift_coefficient  | number | —     | 1.0                          | [0, 100]     | C_L                             |
// | rotational_lift   | number | —     | 1.0                          | [0, 100]     | C_R                             |
// | torque            | number | —     | 0.25                         | [0, 100]     | C_m                             |
// | angular_damping   | number | 1/s   | 6.0                          | [0, 1e4]     | D_ω                             |
// | spin              | number | rad/s | 3.0                          | [0, 1e3]     | angular speed at birth, random axis |
// | gravity           | vec3   | m/s²  | [0, 0, -9.81]                | finite       | g                               |
// | collision, restitution, friction: engine/sim/particles/collisions.h (leaves bounce with 0.1 and 0.8)              |
//
// Attractors and springs ([[attractor]], [[spring]]: forces.h) act on leaves as on dust.
//
// Newborn leaves get an orientation uniform over all rotations and an angular velocity of `spin`
// about a uniform axis, from the counter-based generator keyed on (seed, particle id).
#include <cstddef>
#include <cstdint>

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

struct LeafDef {
    SecondOrderMethod method{SecondOrderScheme::StaggeredSymplecticEuler, {}};
    bool allowUnstable = false;
    double mass = 0.001;           // kg
    double size = 0.08;            // m
    double airDensity = 1.225;     // kg/m³
    double dragCoefficient = 1.2;  // C_D
    double edgeDrag = 0.1;         // f
    double liftCoefficient = 1.0;  // C_L
    double rotationalLift = 1.0;   // C_R
    double torque = 0.25;          // C_m
    double angularDamping = 6.0;   // 1/s
    double spin = 3.0;             // rad/s
    Vec3d gravity{0.0, 0.0, -9.81};
    NewtonSettings newton{1e-4, 8};
    CollisionDef collision{CollisionResponse::Bounce, 0.1, 0.8};

    /// k = ρ_air A / (2m), 1/m: the drag per unit mass of a unit coefficient.
    double dragPerMass() const;
    /// The terminal fall speed in still air when held broadside (c = 1) and edge-on (c = 0).
    double broadsideTerminalSpeed() const;
    double edgeOnTerminalSpeed() const;
};

/// The translational acceleration of the leaves of one population, reading each leaf's orientation
/// and angular velocity from its columns (`first` indexes them).
class LeafAcceleration {
public:
    LeafAcceleration(const WindField& wind, const LeafDef& def, ForcesDef forces = {});

    bool linearInVelocity() const { return false; }
    const Forces& forces() const { return mForces; }
    /// The emitter column, partner map and snapshot the forces read; set before every pass.
    void setForceInputs(const ForceInputs& inputs) { mForceInputs = inputs; }

    /// The leaves whose orientation accelerate() reads; set before each use.
    void bind(const ParticleSet* particles) { mParticles = particles; }
    void accelerate(double t, std::size_t first, Vec3Span<const float> x, Vec3Span<const float> v, Vec3Span<float> a,
                    AccelerationJacobians<float> jacobians) const;

private:
    const WindField& mWind;
    const ParticleSet* mParticles = nullptr;
    float mDrag, mEdge, mLift, mRotationalLift;  // k C_D, f, k C_L, k C_R ℓ
    Vec3f mGravity;
    Forces mForces;
    ForceInputs mForceInputs;
};

class LeafIntegrator final : public SecondOrderKind<LeafAcceleration> {
public:
    LeafIntegrator(const LeafDef& def, const WindField& wind, std::uint64_t seed = 0, ForcesDef forces = {});

    SchemeLimits schemeLimits() const override { return mLimits; }
    bool tracksRotation() const override { return true; }
    StepLimits beginStep(ParticleSet& particles, double t) override;
    void step(ParticleSet& particles, const Step& step) override;
    void stepNewborns(ParticleSet& particles, std::size_t first, const float* durations, double time) override;

private:
    /// Advances the orientation and angular velocity of particles [offset, offset + n), each by
    /// durations[i] (or `duration` when durations is null), from the wind at `time`.
    void turn(ParticleSet& particles, std::size_t offset, std::size_t n, double time, float duration,
              const float* durations) const;

    LeafDef mDef;
    const WindField& mWind;
    SchemeLimits mLimits;
    std::uint64_t mSeed;
    float mPitchStiffness;  // 16 k C_m / ℓ, 1/m²: times |w|² the broadside spring, 1/s²
};

}  // namespace windfx
