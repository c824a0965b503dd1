#pragma once
// The one implicit solve every implicit scheme of second_order_step.h reduces to: find the
// acceleration A with
//     A = a(X₀ + c_x A, V₀ + c_v A, t)
// for each particle of a chunk, where X₀, V₀, c_x, c_v come from the scheme (backward Euler:
// X₀ = x + Δt v, c_x = Δt², V₀ = v, c_v = Δt). Newton's method on the residual R(A) = A − a(…)
// with Jacobian I − c_x ∂a/∂x − c_v ∂a/∂v, a 3×3 system per particle solved with Eigen.
//
// When the model is linear in v and the solve does not move x (c_x = 0), one Newton step is
// exact: that is the closed form, taken without a second evaluation (in float, the particle
// kinds' case, by the SIMD kernel linearImplicitSolve of implicit_kernels.h). Otherwise Newton iterates
// until the velocity change of its last correction, |δ|(c_v + c_x/Δt), is below
// tolerance · (|V| + 1 m/s), or the iteration cap is reached; particles that did not converge are
// counted, never silently accepted as converged. Each particle's iterations depend only on that
// particle, so results never depend on which particles share a chunk.
#include <Eigen/Dense>
#include <cmath>
#include <cstdint>
#include <type_traits>

#include "engine/sim/schemes/acceleration_model.h"
#include "engine/sim/schemes/implicit_kernels.h"
#include "engine/sim/schemes/motion_chunk.h"

namespace windfx {

struct NewtonSettings {
    double tolerance = 1e-4;  // relative velocity change at which an iteration has converged
    int maxIterations = 8;    // evaluations of a per solve at most
};

/// Solves, for every particle i < n of the chunk, A = a(xBase + cx·A, vBase + cv·A, time). A holds
/// the initial guess on entry and the solution on return. `step` (per particle) scales the
/// position part of the convergence measure.
template <class T, AccelerationModel<T> M>
void solveImplicitAcceleration(const M& model, double time, std::size_t first, Vec3Span<const T> xBase,
                               Vec3Span<const T> vBase, const T* cx, const T* cv, const T* step, bool positionImplicit,
                               Vec3Span<T> A, const NewtonSettings& settings, SolveCounts& counts)
{
    const std::size_t n = A.size;
    ChunkVec3<T> X, V, F;
    ChunkJacobian<T> dadx, dadv;
    const bool closedForm = model.linearInVelocity() && !positionImplicit;
    if constexpr (std::is_same_v<T, float>) {
        if (closedForm) {
            // The particle kinds' case (dust's drag): straight loops and one SIMD kernel, where
            // the general loop below runs scalar Eigen per particle.
            for (std::size_t i = 0; i < n; ++i) {
                X.x[i] = xBase.x[i] + cx[i] * A.x[i], X.y[i] = xBase.y[i] + cx[i] * A.y[i];
                X.z[i] = xBase.z[i] + cx[i] * A.z[i];
                V.x[i] = vBase.x[i] + cv[i] * A.x[i], V.y[i] = vBase.y[i] + cv[i] * A.y[i];
                V.z[i] = vBase.z[i] + cv[i] * A.z[i];
            }
            evaluateAcceleration<T>(model, time, first, X.cspan(n), V.cspan(n), F.span(n),
                                    AccelerationJacobians<T>{nullptr, dadv.columns});
            const float* const f[3] = {F.x, F.y, F.z};
            float* const a[3] = {A.x, A.y, A.z};
            const std::size_t nonFinite = implicitKernels().linearImplicitSolve(dadv.columns, cv, f, a, n);
            counts.solves += n, counts.iterations += n,
                counts.unconverged += nonFinite;  // non-finite: the kind reaps it
            return;
        }
    }
    std::uint8_t done[kMotionChunk] = {};
    const int iterations = closedForm ? 1 : settings.maxIterations;
    std::size_t remaining = n;
    counts.solves += n;

    for (int it = 0; it < iterations && remaining > 0; ++it) {
        for (std::size_t i = 0; i < n; ++i) {
            if (done[i]) continue;
            X.x[i] = xBase.x[i] + cx[i] * A.x[i], X.y[i] = xBase.y[i] + cx[i] * A.y[i],
            X.z[i] = xBase.z[i] + cx[i] * A.z[i];
            V.x[i] = vBase.x[i] + cv[i] * A.x[i], V.y[i] = vBase.y[i] + cv[i] * A.y[i],
            V.z[i] = vBase.z[i] + cv[i] * A.z[i];
        }
        evaluateAcceleration<T>(model, time, first, X.cspan(n), V.cspan(n), F.span(n),
                                AccelerationJacobians<T>{positionImplicit ? dadx.columns : nullptr, dadv.columns});
        for (std::size_t i = 0; i < n; ++i) {
            if (done[i]) continue;
            ++counts.iterations;
            Eigen::Matrix<T, 3, 3> J;
            for (int r = 0; r < 3; ++r) {
                for (int k = 0; k < 3; ++k) {
                    const T jx = positionImplicit ? dadx.columns[3 * r + k][i] : T(0);
                    J(r, k) = T(r == k) - cx[i] * jx - cv[i] * dadv.columns[3 * r + k][i];
                }
            }
            const Eigen::Matrix<T, 3, 1> R(A.x[i] - F.x[i], A.y[i] - F.y[i], A.z[i] - F.z[i]);
            // The closed form's J = I − k ∂a/∂v is diagonally dominant for drag: Eigen's direct
            // 3 × 3 inverse (cofactors) is exact enough there and 3× cheaper than a pivoted LU,
            // which Newton keeps for position-implicit steps.
            const Eigen::Matrix<T, 3, 1> delta = closedForm ? Eigen::Matrix<T, 3, 1>(-(J.inverse() * R))
                                                            : Eigen::Matrix<T, 3, 1>(-J.partialPivLu().solve(R));
            A.x[i] += delta.x(), A.y[i] += delta.y(), A.z[i] += delta.z();
            const T weight = cv[i] + (step[i] > T(0) ? cx[i] / step[i] : T(0));
            const T change = delta.cwiseAbs().maxCoeff() * weight;
            const T speed = std::max({std::abs(V.x[i]), std::abs(V.y[i]), std::abs(V.z[i])});
            if (!std::isfinite(A.x[i] + A.y[i] + A.z[i])) {
                done[i] = 1, --remaining, ++counts.unconverged;  // counted; the kind reaps it
            } else if (closedForm || change <= T(settings.tolerance) * (speed + T(1))) {
                done[i] = 1, --remaining;
            }
        }
    }
    counts.unconverged += remaining;
}

}  // namespace windfx
