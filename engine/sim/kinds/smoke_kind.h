#pragma once
// The smoke particle kind: first-order motion with no inertia, dx/dt = u(x, t) + b. Smoke is
// light enough to follow the air exactly, so its state is its position alone; b is an optional
// constant buoyancy velocity (hot smoke rising through the air).
#include <cstddef>

#include "core/vec3.h"
#include "engine/sim/kinds/kind_integrator.h"
#include "engine/sim/particles/collisions.h"
#include "engine/sim/schemes/first_order_scheme.h"
#include "fields/wind_field.h"

namespace windfx {

/// Preset table [smoke] (read by engine/scene/kind_tables.cpp)
/// | key        | type   | default | range                | meaning                      |
/// |------------|--------|---------|----------------------|------------------------------|
/// | integrator | string | "rk2"   | euler, rk2, rk3, rk4 | first-order scheme for smoke |
/// | buoyancy   | vec3   | [0,0,0] | finite, m/s          | velocity added to the wind's |
/// | collision, restitution, friction: engine/sim/particles/collisions.h                     |
struct SmokeDef {
    FirstOrderScheme scheme = FirstOrderScheme::RK2;
    Vec3d buoyancy{0.0, 0.0, 0.0};  // m/s, added to the wind
    CollisionDef collision;         // pushed back out of obstacles
};

/// Advances every position by one step [t0, t0 + dt] of dx/dt = u(x, t) + buoyancy. `windAtStart`,
/// when given, holds u(x, t0) + buoyancy already (the scheme's first stage) and is not sampled again;
/// `start`, when given, receives every position as it was before the step.
void advanceSmoke(FirstOrderScheme scheme, const WindField& wind, Vec3Span<float> positions, double t0, double dt,
                  Vec3Span<const float> windAtStart = {}, Vec3f buoyancy = {}, Vec3Span<float> start = {});

/// Advances position i by its own duration duration[i] (a newborn's partial step). The wind is
/// sampled at the single time `time`: the durations are at most one step, so this costs a
/// time error of order Δt·∂u/∂t once per particle.
void advanceSmokePartial(FirstOrderScheme scheme, const WindField& wind, Vec3Span<float> positions,
                         const float* duration, double time, Vec3f buoyancy = {});

/// velocities[i] = u(positions[i], time).
void sampleWind(const WindField& wind, Vec3Span<const float> positions, Vec3Span<float> velocities, double time);

/// Smoke in the simulation loop. Its limit is the wind's CFL: the first stage of every scheme,
/// u(x, t₀), does not depend on Δt, so beginStep() samples it into v, takes the fastest
/// particle's speed from it, and step() reuses it. At a frame time v is sampled for output
/// only in a set that keeps its velocity columns; a simulation's smoke keeps none between frames
/// (wind_velocity.h), so its next frame samples its first stage afresh.
class SmokeIntegrator final : public KindIntegrator {
public:
    SmokeIntegrator(FirstOrderScheme scheme, const WindField& wind, Vec3f buoyancy = {})
        : mScheme(scheme), mWind(wind), mBuoyancy(buoyancy)
    {
    }

    SchemeLimits schemeLimits() const override { return {}; }
    StepLimits beginStep(ParticleSet& particles, double t) override;
    void step(ParticleSet& particles, const Step& step) override;
    void stepRecordingStart(ParticleSet& particles, const Step& step, Vec3Span<float> start) override;
    void stepNewborns(ParticleSet& particles, std::size_t first, const float* durations, double time) override;
    void finishFrame(ParticleSet& particles, double t) override;

protected:
    void saveKindState(std::vector<std::uint64_t>& words) const override;
    bool restoreKindState(std::span<const std::uint64_t> words) override;

private:
    void sampleVelocity(ParticleSet& particles, double t);  // v = u(x, t) + b

    FirstOrderScheme mScheme;
    const WindField& mWind;
    Vec3f mBuoyancy;
    bool mVelocityCurrent = false;  // v = u(x, mVelocityTime) for every particle
    double mVelocityTime = 0.0;
};

}  // namespace windfx
