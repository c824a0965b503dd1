#include "engine/sim/kinds/dust_kind.h"

#include <algorithm>
#include <cmath>

#include "core/largest_length.h"
#include "core/parallel.h"
#include "emitters/counter_rng.h"
#include "engine/sim/kinds/brownian_kernels.h"
#include "engine/sim/schemes/second_order_step.h"

namespace windfx {

DustAcceleration::DustAcceleration(const WindField& wind, const DustDef& def, ForcesDef forces)
    : mWind(wind), mDrag(def.drag), mQuadraticDrag(def.quadraticDrag), mGravity(def.gravity), mForces(std::move(forces))
{
}

template <class T>
void DustAcceleration::accelerate(double t, std::size_t first, Vec3Span<const T> x, Vec3Span<const T> v, Vec3Span<T> a,
                                  AccelerationJacobians<T> jacobians) const
{
    const std::size_t n = x.size;
    // The wind goes into a first (and ∂u/∂x into the position Jacobian), then a in place.
    mWind.sample<T>(t, x, a, jacobians.position);
    const T d = T(mDrag), c = T(mQuadraticDrag);
    const T gx = T(mGravity.x), gy = T(mGravity.y), gz = T(mGravity.z);
    if (c == T(0)) {
        for (std::size_t i = 0; i < n; ++i) {
            a.x[i] = gx + d * (a.x[i] - v.x[i]);
            a.y[i] = gy + d * (a.y[i] - v.y[i]);
            a.z[i] = gz + d * (a.z[i] - v.z[i]);
        }
        if (jacobians.position) {
            for (int k = 0; k < 9; ++k)
                for (std::size_t i = 0; i < n; ++i) jacobians.position[k][i] *= d;
        }
        if (jacobians.velocity) {
            for (int k = 0; k < 9; ++k) {
                const T value = (k % 4 == 0) ? -d : T(0);  // the diagonal is k = 0, 4, 8
                for (std::size_t i = 0; i < n; ++i) jacobians.velocity[k][i] = value;
            }
        }
    } else {
        for (std::size_t i = 0; i < n; ++i) {
            // w = v − u; a = g − D w − c|w| w; −∂a/∂v = M = (D + c|w|) I + c w wᵀ/|w|, ∂a/∂x = M ∂u/∂x.
            const T w[3] = {v.x[i] - a.x[i], v.y[i] - a.y[i], v.z[i] - a.z[i]};
            const T speed = std::sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
            const T rate = d + c * speed;
            a.x[i] = gx - rate * w[0], a.y[i] = gy - rate * w[1], a.z[i] = gz - rate * w[2];
            T M[9];
            for (int r = 0; r < 3; ++r)
                for (int q = 0; q < 3; ++q)
                    M[3 * r + q] = (r == q ? rate : T(0)) + (speed > T(0) ? c * w[r] * w[q] / speed : T(0));
            if (jacobians.position) {
                T J[9];
                for (int k = 0; k < 9; ++k) J[k] = jacobians.position[k][i];
                for (int r = 0; r < 3; ++r) {
                    for (int q = 0; q < 3; ++q) {
                        jacobians.position[3 * r + q][i] =
                            M[3 * r] * J[q] + M[3 * r + 1] * J[3 + q] + M[3 * r + 2] * J[6 + q];
                    }
                }
            }
            if (jacobians.velocity) {
                for (int k = 0; k < 9; ++k) jacobians.velocity[k][i] = -M[k];
            }
        }
    }
    if (!mForces.empty()) mForces.accumulate<T>(first, x, v, a, jacobians, mForceInputs);
}

template void DustAcceleration::accelerate<float>(double, std::size_t, Vec3Span<const float>, Vec3Span<const float>,
                                                  Vec3Span<float>, AccelerationJacobians<float>) const;
template void DustAcceleration::accelerate<double>(double, std::size_t, Vec3Span<const double>, Vec3Span<const double>,
                                                   Vec3Span<double>, AccelerationJacobians<double>) const;

DustIntegrator::DustIntegrator(const DustDef& def, const WindField& wind, std::uint64_t seed, ForcesDef forces)
    : SecondOrderKind(def.method, def.newton, DustAcceleration(wind, def, std::move(forces))),
      mDef(def),
      mLimits(measureLimits(def.method)),
      mSeed(seed)
{
}

double DustIntegrator::largestRelativeSpeed(const ParticleSet& p, double t) const
{
    constexpr std::size_t chunk = kMotionChunk;
    std::vector<double> largest((p.size() + chunk - 1) / chunk, 0.0);
    forEachChunk(p.size(), chunk, [&](std::size_t begin, std::size_t end) {
        const std::size_t n = end - begin;
        ChunkVec3<float> u;
        mAcceleration.wind().sample<float>(t, p.positions().subspan(begin, n), u.span(n));
        double m = 0.0;
        for (std::size_t i = 0; i < n; ++i) {
            const double wx = double(p.vx[begin + i]) - u.x[i], wy = double(p.vy[begin + i]) - u.y[i],
                         wz = double(p.vz[begin + i]) - u.z[i];
            m = std::max(m, wx * wx + wy * wy + wz * wz);
        }
        largest[begin / chunk] = std::sqrt(m);
    });
    return largest.empty() ? 0.0 : *std::max_element(largest.begin(), largest.end());
}

void DustIntegrator::jitter(ParticleSet& p, double dt)
{
    ++mSteps;
    if (mDef.brownian <= 0.0) return;
    const double scale = mDef.brownian * std::sqrt(dt);
    const std::uint64_t stepKey = mSeed ^ mix64(mSteps * 0x9e3779b97f4a7c15ULL);
    // Each particle's four random words come from its own counter stream (keyed by id and step),
    // which one SIMD kernel draws and turns into three normals by Box–Muller (brownian_kernels.h).
    constexpr std::uint32_t kStream = 0xB7;
    const std::uint64_t keyPrefix = mix64(mix64(stepKey + 0x9e3779b97f4a7c15ULL) ^ kStream);
    const BrownianKernels& kernels = brownianKernels();
    forEachChunk(p.size(), 4096, [&](std::size_t begin, std::size_t end) {
        kernels.counterGaussianKicks(keyPrefix, &p.id[begin], end - begin, float(scale), &p.vx[begin], &p.vy[begin],
                                     &p.vz[begin]);
    });
}

StepLimits DustIntegrator::beginStep(ParticleSet& particles, double t)
{
    StepLimits limits;
    // The drag rates: D, plus the quadratic drag's largest linearised rate 2c|w| (along w).
    limits.damping = mAcceleration.drag();
    if (mAcceleration.quadraticDrag() > 0.0)
        limits.damping += 2.0 * mAcceleration.quadraticDrag() * largestRelativeSpeed(particles, t);
    limits.speed = largestLength<float>(particles.velocities());
    if (!mAcceleration.forces().empty()) {
        prepareForces(particles);
        // Bounds per particle sum; a spring's damping adds to the drag of the same particle.
        limits.addForce(mAcceleration.forces().limits(particles.positions(), mSnapshot.inputs()));
    }
    return limits;
}

void DustIntegrator::step(ParticleSet& particles, const Step& step)
{
    stepAll(particles, step, [](const MotionChunk<float>&, float) {});
    jitter(particles, step.duration());
}

void DustIntegrator::stepRecordingStart(ParticleSet& particles, const Step& step, Vec3Span<float> start)
{
    // Each chunk's positions copied just before it moves, while they are in cache.
    stepAll(particles, step, [&](const MotionChunk<float>& chunk, float) {
        std::copy(chunk.x.x, chunk.x.x + chunk.size(), start.x + chunk.first);
        std::copy(chunk.x.y, chunk.x.y + chunk.size(), start.y + chunk.first);
        std::copy(chunk.x.z, chunk.x.z + chunk.size(), start.z + chunk.first);
    });
    jitter(particles, step.duration());
}

void DustIntegrator::stepNewborns(ParticleSet& particles, std::size_t first, const float* durations, double time)
{
    if (particles.tracksDrift()) {
        for (std::size_t i = first; i < particles.size(); ++i) particles.drift[i] = 0.0f;  // in step at birth
    }
    stepNewbornsFrom(particles, first, durations, time, [](const MotionChunk<float>&, const float*) {});
}

}  // namespace windfx
