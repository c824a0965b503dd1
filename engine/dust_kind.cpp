#include "engine/dust_kind.h"

#include <cmath>
#include <mutex>
#include <numbers>

#include "core/largest_length.h"
#include "core/parallel.h"
#include "emitters/counter_rng.h"
#include "engine/second_order_step.h"

namespace windfx {

DustAcceleration::DustAcceleration(const WindField& wind, const DustDef& def)
    : mWind(wind),
      mDrag(static_cast<float>(def.drag)),
      mGravity{float(def.gravity.x), float(def.gravity.y), float(def.gravity.z)}
{
}

void DustAcceleration::accelerate(double t, std::size_t, Vec3Span<const float> x, Vec3Span<const float> v,
                                  Vec3Span<float> a, AccelerationJacobians<float> jacobians) const
{
    const std::size_t n = x.size;
    // The wind goes into a first, then a = g + D (u − v) in place.
    mWind.sample<float>(t, x, a, jacobians.position);
    const float d = mDrag;
    for (std::size_t i = 0; i < n; ++i) {
        a.x[i] = mGravity.x + d * (a.x[i] - v.x[i]);
        a.y[i] = mGravity.y + d * (a.y[i] - v.y[i]);
        a.z[i] = mGravity.z + d * (a.z[i] - v.z[i]);
    }
    if (jacobians.position) {
        for (int k = 0; k < 9; ++k)
            for (std::size_t i = 0; i < n; ++i) jacobians.position[k][i] *= d;
    }
    if (jacobians.velocity) {
        for (int k = 0; k < 9; ++k) {
            const float value = (k % 4 == 0) ? -d : 0.0f;  // the diagonal is k = 0, 4, 8
            for (std::size_t i = 0; i < n; ++i) jacobians.velocity[k][i] = value;
        }
    }
}

DustIntegrator::DustIntegrator(const DustDef& def, const WindField& wind, std::uint64_t seed)
    : mDef(def), mAcceleration(wind, def), mLimits(measureLimits(def.method)), mSeed(seed)
{
}

void DustIntegrator::jitter(ParticleSet& p, double dt)
{
    ++mSteps;
    if (mDef.brownian <= 0.0) return;
    const double scale = mDef.brownian * std::sqrt(dt);
    const std::uint64_t stepKey = mSeed ^ mix64(mSteps * 0x9e3779b97f4a7c15ULL);
    forEachChunk(p.size(), 4096, [&](std::size_t begin, std::size_t end) {
        for (std::size_t i = begin; i < end; ++i) {
            CounterRng rng(stepKey, 0xB7, static_cast<std::uint64_t>(p.id[i]));
            // Box–Muller: two uniforms give two independent normals; three axes need two pairs.
            double normal[4];
            for (int k = 0; k < 4; k += 2) {
                const double r = std::sqrt(-2.0 * std::log1p(-rng.uniform()));
                const double phi = 2.0 * std::numbers::pi * rng.uniform();
                normal[k] = r * std::cos(phi), normal[k + 1] = r * std::sin(phi);
            }
            p.vx[i] += float(scale * normal[0]), p.vy[i] += float(scale * normal[1]),
                p.vz[i] += float(scale * normal[2]);
        }
    });
}

template <class Body>
void DustIntegrator::forEachMotionChunk(ParticleSet& p, std::size_t first, const Body& body)
{
    std::mutex countsMutex;
    forEachChunk(p.size() - first, kMotionChunk, [&](std::size_t begin, std::size_t end) {
        const std::size_t offset = first + begin, n = end - begin;
        MotionChunk<float> chunk{p.positions().subspan(offset, n), p.velocities().subspan(offset, n),
                                 p.tracksDrift() ? p.drift.data() + offset : nullptr, offset};
        SolveCounts counts;
        body(chunk, begin, counts);
        // Integer sums: the totals do not depend on the order chunks finish in.
        std::lock_guard lock(countsMutex);
        mCounts.add(counts);
    });
}

StepLimits DustIntegrator::beginStep(ParticleSet& particles, double)
{
    StepLimits limits;
    limits.damping = mAcceleration.drag();
    limits.speed = largestLength<float>(particles.velocities());
    return limits;
}

void DustIntegrator::step(ParticleSet& particles, const Step& step)
{
    StepSpan<float> span;
    span.time = step.t0, span.duration = static_cast<float>(step.duration());
    forEachMotionChunk(particles, 0, [&](MotionChunk<float> chunk, std::size_t, SolveCounts& counts) {
        stepMotion<float>(mDef.method, mAcceleration, chunk, span, mDef.newton, counts);
    });
    jitter(particles, step.duration());
}

void DustIntegrator::stepNewborns(ParticleSet& particles, std::size_t first, const float* durations, double time)
{
    if (particles.tracksDrift()) {
        for (std::size_t i = first; i < particles.size(); ++i) particles.drift[i] = 0.0f;  // in step at birth
    }
    forEachMotionChunk(particles, first, [&](MotionChunk<float> chunk, std::size_t begin, SolveCounts& counts) {
        StepSpan<float> span;
        span.time = time, span.durations = durations + begin;
        stepMotion<float>(mDef.method, mAcceleration, chunk, span, mDef.newton, counts);
    });
}

void DustIntegrator::finishFrame(ParticleSet& particles, double t)
{
    forEachMotionChunk(particles, 0, [&](MotionChunk<float> chunk, std::size_t, SolveCounts& counts) {
        finishStaggeredMotion<float>(mDef.method, mAcceleration, chunk, t, mDef.newton, counts);
    });
}

}  // namespace windfx
