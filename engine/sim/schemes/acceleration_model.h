#pragma once
// What a second-order particle kind tells the integrator: its acceleration a(x, v, t) for a
// batch of particles and, when an implicit scheme asks, the Jacobians ∂a/∂x and ∂a/∂v. The
// schemes (second_order_step.h) are written once against this interface and used both by the
// particle kinds (float) and by the scheme measurements on the notes' test equations (double).
#include <algorithm>
#include <concepts>
#include <cstddef>

#include "core/vec3.h"

namespace windfx {

/// Nine arrays per Jacobian, m[3i+k][p] = ∂a_i/∂(x or v)_k at particle p; a null pointer array
/// means "not needed".
template <class T>
struct AccelerationJacobians {
    T* const* position = nullptr;  // ∂a/∂x, 1/s²
    T* const* velocity = nullptr;  // ∂a/∂v, 1/s
};

/// The largest rates over a batch of particles, from which a stable and accurate Δt follows
/// (step_controller.h).
struct StepLimits {
    double damping = 0.0;    // 1/s: D in a = −Dv (the largest drag rate)
    double stiffness = 0.0;  // 1/s²: K in a = −Kx (the stiffest spring)
    double speed = 0.0;      // m/s: the fastest particle, for the wind's CFL limit

    void include(const StepLimits& other)
    {
        damping = std::max(damping, other.damping);
        stiffness = std::max(stiffness, other.stiffness);
        speed = std::max(speed, other.speed);
    }
    /// A force acting on the same particles: its damping adds to theirs, and the stiffest of the
    /// two bounds the step.
    void addForce(const StepLimits& force)
    {
        damping += force.damping;
        stiffness = std::max(stiffness, force.stiffness);
        speed = std::max(speed, force.speed);
    }
};

/// accelerate(t, first, x, v, a, jacobians): a[p] = a(x[p], v[p], t) for the particles
/// first, first+1, … of the population (`first` lets a model read per-particle data).
/// linearInVelocity() declares a(x, v) = a(x, 0) + (∂a/∂v) v with ∂a/∂v independent of v, so a
/// solve implicit in v alone is exact after one Newton step (the closed form). It is a run-time
/// property of the model (dust is linear in v unless its quadratic drag is enabled), asked once
/// per chunk, never per particle.
template <class M, class T>
concept AccelerationModel = requires(const M& m, double t, std::size_t first, Vec3Span<const T> x, Vec3Span<const T> v,
                                     Vec3Span<T> a, AccelerationJacobians<T> jacobians)
{
    m.accelerate(t, first, x, v, a, jacobians);
    {
        m.linearInVelocity()
        } -> std::convertible_to<bool>;
};

/// Calls m.accelerate with const spans, so models may deduce T from them.
template <class T, class M>
void evaluateAcceleration(const M& m, double t, std::size_t first, Vec3Span<const T> x, Vec3Span<const T> v,
                          Vec3Span<T> a, AccelerationJacobians<T> jacobians = {})
{
    m.accelerate(t, first, x, v, a, jacobians);
}

}  // namespace windfx
