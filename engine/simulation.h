#pragma once
// The simulation loop. A frame is a fixed number of substeps, each a list of stages:
//   integrate → age → emit → reap
// integrate moves the particles that were alive at the start of the step; emit adds the step's
// newborns, each advanced from its own birth time to the end of the step; reap removes every
// particle whose age reached its life. After the last substep the output velocity v is
// sampled at the frame time.
#include <cstdint>
#include <vector>

#include "emitters/births.h"
#include "emitters/sphere_emitter.h"
#include "engine/frame_clock.h"
#include "engine/particle_set.h"
#include "engine/scene.h"

namespace windfx {

class Simulation {
public:
    explicit Simulation(SceneDef scene);

    /// Runs the substeps from frame() to frame() + 1.
    void advanceFrame();

    /// The frame the state is at: 0 before the first advanceFrame().
    std::int64_t frame() const { return mFrame; }
    double time() const { return mClock.frameTime(mFrame); }
    const ParticleSet& particles() const { return mParticles; }
    const SceneDef& scene() const { return mScene; }
    const FrameClock& clock() const { return mClock; }
    std::uint64_t totalBorn() const;
    std::uint64_t totalDied() const { return mDied; }

private:
    void step(double t0, double t1);
    void integrate(double t0, double t1);
    void age(double dt);
    void emit(double t0, double t1);
    void reap();

    SceneDef mScene;
    FrameClock mClock;
    std::vector<SphereEmitter> mEmitters;
    ParticleSet mParticles;
    Births mBirths;                      // scratch, reused every step
    std::vector<float> mBirthDurations;  // scratch: each newborn's part of the step, s
    std::vector<std::uint8_t> mDead;     // scratch
    std::int64_t mFrame = 0;
    std::uint64_t mDied = 0;
};

}  // namespace windfx
