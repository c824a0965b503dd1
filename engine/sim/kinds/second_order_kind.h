#pragma once
// What every second-order kind (dust_kind.h, leaf_kind.h) does the same way: its scheme
// (second_order_step.h) run over the particles in chunks of kMotionChunk, for a step, for the
// newborns' partial steps and for the staggered schemes' closing half kick at a frame time, each
// pass preceded by the forces' snapshot of every particle (forces.h: partner terms read a state no
// chunk is writing). A kind adds its own acceleration model and whatever it does per chunk before
// the motion (leaves turn first).
#include <cstddef>
#include <utility>

#include "engine/sim/kinds/kind_integrator.h"
#include "engine/sim/particles/forces.h"
#include "engine/sim/schemes/second_order_scheme.h"
#include "engine/sim/schemes/second_order_step.h"

namespace windfx {

template <class Acceleration>
class SecondOrderKind : public KindIntegrator {
public:
    bool tracksDrift() const override { return mMethod.staggered(); }

    void finishFrame(ParticleSet& particles, double t) override
    {
        if (mMethod.staggered()) prepareForces(particles);  // the closing kick
        forEachMotionChunk(particles, 0, [&](MotionChunk<float> chunk, std::size_t, SolveCounts& counts) {
            finishStaggeredMotion<float>(mMethod, mAcceleration, chunk, t, mNewton, counts);
        });
    }

protected:
    SecondOrderKind(SecondOrderMethod method, NewtonSettings newton, Acceleration acceleration)
        : mMethod(method), mNewton(newton), mAcceleration(std::move(acceleration))
    {
    }

    /// Before every pass that evaluates the acceleration: a model that reads the particles' own
    /// columns is pointed at them (they may have moved since the last pass), and the forces'
    /// partner map and snapshot are taken from the particles as they are now.
    void prepareForces(const ParticleSet& particles)
    {
        if constexpr (requires { mAcceleration.bind(&particles); }) mAcceleration.bind(&particles);
        const Forces& forces = mAcceleration.forces();
        if (forces.empty()) return;
        mSnapshot.capture(particles, forces.usesPartners());
        mAcceleration.setForceInputs(mSnapshot.inputs());
    }

    /// One step [t0, t0 + dt] of every particle; beforeMotion(chunk, dt) runs first on each chunk.
    template <class BeforeMotion>
    void stepAll(ParticleSet& particles, const Step& step, const BeforeMotion& beforeMotion)
    {
        StepSpan<float> span;
        span.time = step.t0, span.duration = static_cast<float>(step.duration());
        prepareForces(particles);
        forEachMotionChunk(particles, 0, [&](MotionChunk<float> chunk, std::size_t, SolveCounts& counts) {
            beforeMotion(chunk, span.duration);
            stepMotion<float>(mMethod, mAcceleration, chunk, span, mNewton, counts);
        });
    }

    /// The newborns [first, size) each advanced by its own part of the step, durations[i − first],
    /// with the wind at `time`; beforeMotion(chunk, chunkDurations) runs first on each chunk.
    template <class BeforeMotion>
    void stepNewbornsFrom(ParticleSet& particles, std::size_t first, const float* durations, double time,
                          const BeforeMotion& beforeMotion)
    {
        prepareForces(particles);
        forEachMotionChunk(particles, first, [&](MotionChunk<float> chunk, std::size_t begin, SolveCounts& counts) {
            beforeMotion(chunk, durations + begin);
            StepSpan<float> span;
            span.time = time, span.durations = durations + begin;
            stepMotion<float>(mMethod, mAcceleration, chunk, span, mNewton, counts);
        });
    }

    SecondOrderMethod mMethod;
    NewtonSettings mNewton;
    Acceleration mAcceleration;
    ForceSnapshot mSnapshot;
};

}  // namespace windfx
