#pragma once
// One step of every second-order scheme (second_order_scheme.h) for a chunk of particles, written
// once against the AccelerationModel interface: float for particle kinds, double for the scheme
// measurements. The formulas are the notes' (h = Δt, a₀ = a(x₀, v₀, t₀)):
//
//   forward-euler             x₁ = x₀ + h v₀,            v₁ = v₀ + h a₀
//   symplectic-euler          v₁ = v₀ + h a₀,            x₁ = x₀ + h v₁
//   common-explicit           Newmark β = 0, γ = 0
//   rk3, rk4                  Runge–Kutta on (x, v) (butcher_tableau.h)
//   backward-euler            v₁ = v₀ + h a(x₁, v₁, t₁),  x₁ = x₀ + h v₁
//   trapezoidal               Newmark β = ¼, γ = ½
//   implicit-compromise       v₁ = v₀ + h a(½(x₀+x₁), v₁, t₀ + ½h),  x₁ = x₀ + ½h(v₀ + v₁)
//   central-differencing      Newmark β = 0, γ = ½
//   newmark                   x₁ = x₀ + h v₀ + ½h²[(1−2β)a₀ + 2βa₁],  v₁ = v₀ + h[(1−γ)a₀ + γa₁]
//   staggered-symplectic-euler      kick  v += ½(h₋ + h) a(x, v, t),  drift x += h v
//   staggered-implicit-explicit     kick  v += ½(h₋ + h) a(x, v_new, t),  drift x += h v
//
// The staggered schemes keep v at half steps: h₋ is the particle's previous drift (0 right after
// a frame time, which makes the first kick the notes' starting half step), and
// finishStaggeredMotion() is the closing half kick that brings v back to the frame time, so x and
// v are in step at every frame. With a varying Δt the kick ½(h₋ + h) is the notes'
// ½(t_{n+1} − t_{n−1}).
#include <cmath>

#include "engine/sim/schemes/acceleration_model.h"
#include "engine/sim/schemes/butcher_tableau.h"
#include "engine/sim/schemes/implicit_solve.h"
#include "engine/sim/schemes/motion_chunk.h"
#include "engine/sim/schemes/second_order_scheme.h"

namespace windfx {

namespace motion_detail {

template <class T>
void copyInto(Vec3Span<const T> from, Vec3Span<T> to)
{
    for (std::size_t i = 0; i < from.size; ++i) to.x[i] = from.x[i], to.y[i] = from.y[i], to.z[i] = from.z[i];
}

// to = a + s·b, per particle scale s(i).
template <class T, class Scale>
void axpy(Vec3Span<const T> a, Scale s, Vec3Span<const T> b, Vec3Span<T> to)
{
    for (std::size_t i = 0; i < a.size; ++i) {
        const T k = s(i);
        to.x[i] = a.x[i] + k * b.x[i], to.y[i] = a.y[i] + k * b.y[i], to.z[i] = a.z[i] + k * b.z[i];
    }
}

template <class T, class Tableau, AccelerationModel<T> M>
void rungeKutta(const Tableau& tab, const M& model, MotionChunk<T> c, const StepSpan<T>& step)
{
    constexpr int stages = Tableau::kStages;
    const std::size_t n = c.size();
    ChunkVec3<T> kx[stages], kv[stages], X, V;  // kx = dx/dt = V_s, kv = dv/dt = a(X_s, V_s)
    for (int s = 0; s < stages; ++s) {
        for (std::size_t i = 0; i < n; ++i) {
            T dx = 0, dy = 0, dz = 0, ex = 0, ey = 0, ez = 0;
            for (int j = 0; j < s; ++j) {
                const T a = static_cast<T>(tab.a[s][j]);
                dx += a * kx[j].x[i], dy += a * kx[j].y[i], dz += a * kx[j].z[i];
                ex += a * kv[j].x[i], ey += a * kv[j].y[i], ez += a * kv[j].z[i];
            }
            const T h = step.h(i);
            X.x[i] = c.x.x[i] + h * dx, X.y[i] = c.x.y[i] + h * dy, X.z[i] = c.x.z[i] + h * dz;
            V.x[i] = c.v.x[i] + h * ex, V.y[i] = c.v.y[i] + h * ey, V.z[i] = c.v.z[i] + h * ez;
        }
        copyInto(V.cspan(n), kx[s].span(n));
        evaluateAcceleration<T>(model, step.at(tab.c[s]), c.first, X.cspan(n), V.cspan(n), kv[s].span(n), {});
    }
    for (std::size_t i = 0; i < n; ++i) {
        T dx = 0, dy = 0, dz = 0, ex = 0, ey = 0, ez = 0;
        for (int s = 0; s < stages; ++s) {
            const T b = static_cast<T>(tab.b[s]);
            dx += b * kx[s].x[i], dy += b * kx[s].y[i], dz += b * kx[s].z[i];
            ex += b * kv[s].x[i], ey += b * kv[s].y[i], ez += b * kv[s].z[i];
        }
        const T h = step.h(i);
        c.x.x[i] += h * dx, c.x.y[i] += h * dy, c.x.z[i] += h * dz;
        c.v.x[i] += h * ex, c.v.y[i] += h * ey, c.v.z[i] += h * ez;
    }
}

// Newmark's family, which holds common-explicit, trapezoidal and central differencing.
template <class T, AccelerationModel<T> M>
void newmark(NewmarkParameters p, const M& model, MotionChunk<T> c, const StepSpan<T>& step,
             const NewtonSettings& newton, SolveCounts& counts)
{
    const std::size_t n = c.size();
    const T beta = static_cast<T>(p.beta), gamma = static_cast<T>(p.gamma);
    ChunkVec3<T> a0, X, V;
    T cx[kMotionChunk], cv[kMotionChunk], h[kMotionChunk];
    evaluateAcceleration<T>(model, step.at(0), c.first, c.x, c.v, a0.span(n), {});
    for (std::size_t i = 0; i < n; ++i) {
        h[i] = step.h(i);
        const T wx = T(0.5) * h[i] * h[i] * (T(1) - T(2) * beta), wv = h[i] * (T(1) - gamma);
        X.x[i] = c.x.x[i] + h[i] * c.v.x[i] + wx * a0.x[i], V.x[i] = c.v.x[i] + wv * a0.x[i];
        X.y[i] = c.x.y[i] + h[i] * c.v.y[i] + wx * a0.y[i], V.y[i] = c.v.y[i] + wv * a0.y[i];
        X.z[i] = c.x.z[i] + h[i] * c.v.z[i] + wx * a0.z[i], V.z[i] = c.v.z[i] + wv * a0.z[i];
        cx[i] = h[i] * h[i] * beta, cv[i] = h[i] * gamma;
    }
    if (p.beta != 0.0 || p.gamma != 0.0) {
        if (!model.linearInVelocity()) {
            for (std::size_t i = 0; i < n; ++i) a0.x[i] = a0.y[i] = a0.z[i] = 0;  // see staggeredKickDrift
        }
        solveImplicitAcceleration<T>(model, step.at(1), c.first, X.cspan(n), V.cspan(n), cx, cv, h, p.beta != 0.0,
                                     a0.span(n), newton, counts);
        axpy<T>(
            X.cspan(n), [&](std::size_t i) { return cx[i]; }, a0.cspan(n), c.x);
        axpy<T>(
            V.cspan(n), [&](std::size_t i) { return cv[i]; }, a0.cspan(n), c.v);
    } else {
        copyInto(X.cspan(n), c.x);
        copyInto(V.cspan(n), c.v);
    }
}

// Backward Euler (c = 1) and the implicit compromise (c = ½): with v₁ = v₀ + h A,
//   A = a(x₀ + c h v₀ + c² h² A, v₁, t₀ + c h),   x₁ = x₀ + h((1−c) v₀ + c v₁).
// For c = 1 the evaluation point is x₁ itself; for c = ½ it is the midpoint ½(x₀ + x₁).
template <class T, AccelerationModel<T> M>
void implicitVelocityStep(T weight, const M& model, MotionChunk<T> c, const StepSpan<T>& step,
                          const NewtonSettings& newton, SolveCounts& counts)
{
    const std::size_t n = c.size();
    ChunkVec3<T> A, X;
    T cx[kMotionChunk], cv[kMotionChunk], h[kMotionChunk];
    if (model.linearInVelocity()) {
        evaluateAcceleration<T>(model, step.at(0), c.first, c.x, c.v, A.span(n), {});  // the initial guess
    } else {
        for (std::size_t i = 0; i < n; ++i) A.x[i] = A.y[i] = A.z[i] = 0;  // see staggeredKickDrift
    }
    for (std::size_t i = 0; i < n; ++i) {
        h[i] = step.h(i);
        const T hx = weight * h[i];
        X.x[i] = c.x.x[i] + hx * c.v.x[i], X.y[i] = c.x.y[i] + hx * c.v.y[i], X.z[i] = c.x.z[i] + hx * c.v.z[i];
        cx[i] = weight * weight * h[i] * h[i], cv[i] = h[i];
    }
    solveImplicitAcceleration<T>(model, step.at(weight), c.first, X.cspan(n), c.v, cx, cv, h, true, A.span(n), newton,
                                 counts);
    for (std::size_t i = 0; i < n; ++i) {
        const T vx = c.v.x[i] + h[i] * A.x[i], vy = c.v.y[i] + h[i] * A.y[i], vz = c.v.z[i] + h[i] * A.z[i];
        const T w0 = h[i] * (T(1) - weight), w1 = h[i] * weight;
        c.x.x[i] += w0 * c.v.x[i] + w1 * vx, c.x.y[i] += w0 * c.v.y[i] + w1 * vy, c.x.z[i] += w0 * c.v.z[i] + w1 * vz;
        c.v.x[i] = vx, c.v.y[i] = vy, c.v.z[i] = vz;
    }
}

// The staggered kick v += k a(x, v or v_new, t) with k = ½(h₋ + h), then the drift x += h v.
// h = 0 (see finishStaggeredMotion) is the closing half kick without a drift.
template <class T, AccelerationModel<T> M>
void staggeredKickDrift(bool implicitVelocity, const M& model, MotionChunk<T> c, const StepSpan<T>& step,
                        const NewtonSettings& newton, SolveCounts& counts)
{
    const std::size_t n = c.size();
    ChunkVec3<T> A;
    T kick[kMotionChunk], zero[kMotionChunk], h[kMotionChunk];
    if (implicitVelocity) {
        // The closed form is exact from any guess: start from 0 and spare an evaluation. A model
        // nonlinear in v (quadratic drag −c|w|w) starts from 0 too: at V = v the drag overestimates
        // the drag at the solution, and from that side Newton approaches monotonically, where the
        // explicit guess v + k a(v) overshoots by k c|w| and Newton first spends log₂(k c|w|) more
        // iterations halving its way back (measured: forces_test.cpp, QuadraticDragNewton…).
        for (std::size_t i = 0; i < n; ++i) A.x[i] = A.y[i] = A.z[i] = 0;
    } else {
        evaluateAcceleration<T>(model, step.at(0), c.first, c.x, c.v, A.span(n), {});
    }
    for (std::size_t i = 0; i < n; ++i) {
        h[i] = step.h(i);
        kick[i] = T(0.5) * (c.lastDrift[i] + h[i]), zero[i] = 0;
    }
    if (implicitVelocity) {
        solveImplicitAcceleration<T>(model, step.at(0), c.first, c.x, c.v, zero, kick, kick, false, A.span(n), newton,
                                     counts);
    }
    for (std::size_t i = 0; i < n; ++i) {
        c.v.x[i] += kick[i] * A.x[i], c.v.y[i] += kick[i] * A.y[i], c.v.z[i] += kick[i] * A.z[i];
        c.x.x[i] += h[i] * c.v.x[i], c.x.y[i] += h[i] * c.v.y[i], c.x.z[i] += h[i] * c.v.z[i];
        c.lastDrift[i] = h[i];
    }
}

}  // namespace motion_detail

/// Advances the chunk by one step of `method`. Staggered methods need c.lastDrift.
template <class T, AccelerationModel<T> M>
void stepMotion(const SecondOrderMethod& method, const M& model, MotionChunk<T> c, const StepSpan<T>& step,
                const NewtonSettings& newton, SolveCounts& counts)
{
    using namespace motion_detail;
    const std::size_t n = c.size();
    if (n == 0) return;
    switch (method.scheme) {
        case SecondOrderScheme::ForwardEuler:
        case SecondOrderScheme::SymplecticEuler: {
            ChunkVec3<T> a;
            evaluateAcceleration<T>(model, step.at(0), c.first, c.x, c.v, a.span(n), {});
            const bool symplectic = method.scheme == SecondOrderScheme::SymplecticEuler;
            for (std::size_t i = 0; i < n; ++i) {
                const T h = step.h(i);
                if (!symplectic) c.x.x[i] += h * c.v.x[i], c.x.y[i] += h * c.v.y[i], c.x.z[i] += h * c.v.z[i];
                c.v.x[i] += h * a.x[i], c.v.y[i] += h * a.y[i], c.v.z[i] += h * a.z[i];
                if (symplectic) c.x.x[i] += h * c.v.x[i], c.x.y[i] += h * c.v.y[i], c.x.z[i] += h * c.v.z[i];
            }
            break;
        }
        case SecondOrderScheme::RK3:
            rungeKutta<T>(kKutta3Tableau, model, c, step);
            break;
        case SecondOrderScheme::RK4:
            rungeKutta<T>(kClassic4Tableau, model, c, step);
            break;
        case SecondOrderScheme::BackwardEuler:
            implicitVelocityStep<T>(T(1), model, c, step, newton, counts);
            break;
        case SecondOrderScheme::ImplicitCompromise:
            implicitVelocityStep<T>(T(0.5), model, c, step, newton, counts);
            break;
        case SecondOrderScheme::StaggeredSymplecticEuler:
        case SecondOrderScheme::StaggeredImplicitExplicit:
            staggeredKickDrift<T>(method.scheme == SecondOrderScheme::StaggeredImplicitExplicit, model, c, step, newton,
                                  counts);
            break;
        case SecondOrderScheme::CommonExplicit:
        case SecondOrderScheme::Trapezoidal:
        case SecondOrderScheme::CentralDifferencing:
        case SecondOrderScheme::Newmark:
            newmark<T>(*method.newmarkForm(), model, c, step, newton, counts);
            break;
    }
}

/// The closing half kick of a staggered method at a frame time: v += ½ h₋ a(x, v, t) (implicit in
/// v for staggered-implicit-explicit), after which x and v are in step and lastDrift is 0. A
/// no-op for the other methods.
template <class T, AccelerationModel<T> M>
void finishStaggeredMotion(const SecondOrderMethod& method, const M& model, MotionChunk<T> c, double time,
                           const NewtonSettings& newton, SolveCounts& counts)
{
    if (!method.staggered() || c.size() == 0) return;
    StepSpan<T> none;
    none.time = time;
    motion_detail::staggeredKickDrift<T>(method.scheme == SecondOrderScheme::StaggeredImplicitExplicit, model, c, none,
                                         newton, counts);
}

}  // namespace windfx
