#pragma once
// The smoke particle kind: first-order motion with no inertia, dx/dt = u(x, t). Smoke is
// light enough to follow the air exactly, so its state is its position alone.
#include <cstddef>

#include "core/vec3.h"
#include "engine/first_order_scheme.h"
#include "fields/wind_field.h"

namespace windfx {

/// Advances every position by one step [t0, t0 + dt] of dx/dt = u(x, t).
void advanceSmoke(FirstOrderScheme scheme, const WindField& wind, Vec3Span<float> positions, double t0, double dt);

/// Advances position i by its own duration duration[i] (a newborn's partial step). The wind is
/// sampled at the single time `time`: the durations are at most one step, so this costs a
/// time error of order Δt·∂u/∂t once per particle.
void advanceSmokePartial(FirstOrderScheme scheme, const WindField& wind, Vec3Span<float> positions,
                         const float* duration, double time);

/// velocities[i] = u(positions[i], time).
void sampleWind(const WindField& wind, Vec3Span<const float> positions, Vec3Span<float> velocities, double time);

}  // namespace windfx
