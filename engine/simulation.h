#pragma once
// The simulation loop. Each particle kind is a population with its own integrator and step
// controller, so smoke and dust each take the steps their own limits allow; every population
// lands exactly on every frame time. A population's step is a list of stages:
//   limits → choose Δt (time_stepper.h) → integrate → age → emit → collide → reap
// integrate moves the particles alive at the start of the step; emit adds the step's newborns
// (second-order kinds with the emitter's initial velocity and a fraction of the wind), each
// advanced from its own birth time to the end of the step; reap removes every particle whose
// age reached its life, that left the domain, or whose state is no longer finite. At the frame time the kind brings v in step with x (smoke: the wind at P;
// staggered schemes: the closing half kick).
#include <cstdint>
#include <memory>
#include <vector>

#include "emitters/births.h"
#include "emitters/emitter.h"
#include "engine/collisions.h"
#include "engine/frame_clock.h"
#include "engine/kind_integrator.h"
#include "engine/particle_set.h"
#include "engine/scene.h"
#include "engine/time_stepper.h"

namespace windfx {

/// The particles of one kind with everything that moves them.
struct Population {
    ParticleKind kind;
    ParticleSet particles;
    std::vector<Emitter> emitters;
    std::unique_ptr<KindIntegrator> integrator;
    StepController controller;
    CollisionDef collision;
    int stepsLastFrame = 0;  // substeps of the last frame
};

/// What one frame did, per population in kind order.
struct FrameStats {
    std::vector<int> steps;               // substeps per population
    std::uint64_t unconvergedSolves = 0;  // implicit solves that did not converge, all kinds, so far
    std::uint64_t solves = 0;             // implicit solves so far
};

/// Deaths so far, by cause; a non-finite particle is removed, never written.
struct DeathCounts {
    std::uint64_t age = 0;        // age reached life
    std::uint64_t outside = 0;    // left the [domain]
    std::uint64_t nonFinite = 0;  // position or velocity became NaN or infinite
    std::uint64_t collision = 0;  // met an obstacle with collision = "kill"
    std::uint64_t dropped = 0;    // born while max_particles were alive: never simulated
    std::uint64_t total() const { return age + outside + nonFinite + collision + dropped; }
};

/// One population's part of SimulationState.
struct PopulationState {
    ParticleKind kind = ParticleKind::Smoke;
    ParticleSet particles;
    std::vector<std::uint64_t> born;        // births so far, per emitter of the population in order
    double previousStep = 0.0;              // s, the step controller's last step
    std::vector<std::uint64_t> integrator;  // KindIntegrator::saveState()
};

/// Everything a simulation carries from one frame to the next, copied out at a frame: what the
/// cache writer writes while the next frame runs, and what a resumed run starts from
/// (state_file.h). Restoring it and advancing gives bit for bit what the original run gave.
struct SimulationState {
    std::int64_t frame = 0;
    double time = 0.0;  // s, the frame's time
    std::uint64_t collisions = 0;
    DeathCounts deaths;
    std::vector<PopulationState> populations;  // in the simulation's population order

    std::vector<const ParticleSet*> particleSets() const;
    std::size_t particleCount() const;
};

class Simulation {
public:
    explicit Simulation(SceneDef scene);
    // The integrators hold references into the scene: a simulation stays where it was built.
    Simulation(const Simulation&) = delete;
    Simulation& operator=(const Simulation&) = delete;

    /// Runs every population from frame() to frame() + 1.
    void advanceFrame();

    /// The frame the state is at: 0 before the first advanceFrame().
    std::int64_t frame() const { return mFrame; }
    double time() const { return mClock.frameTime(mFrame); }
    const SceneDef& scene() const { return mScene; }
    const FrameClock& clock() const { return mClock; }

    /// Populations in kind order (smoke, dust, leaves), only kinds some emitter uses.
    const std::vector<Population>& populations() const { return mPopulations; }
    /// One kind's particles (empty when no emitter has that kind).
    const ParticleSet& particles(ParticleKind kind) const;
    /// Every population's particles, for the cache writer.
    std::vector<const ParticleSet*> particleSets() const;
    std::size_t particleCount() const;
    FrameStats lastFrameStats() const;

    /// A copy of the state at the current frame.
    SimulationState captureState() const;
    /// The state at the current frame with the particles themselves moved into it, not copied:
    /// for writing a frame with no second copy of the particles. The simulation holds none until
    /// takeBackState gets them back; advancing it in between would lose them.
    SimulationState lendState();
    /// Moves back the particles of the state lendState gave at this frame.
    void takeBackState(SimulationState&& state);
    /// Continues from a captured state of a simulation of the same scene. Throws InputError when
    /// the state does not fit this scene (other kinds, emitters or schemes).
    void restoreState(SimulationState state);

    std::uint64_t totalBorn() const;
    using Deaths = DeathCounts;
    /// Particles that met an obstacle so far (killed, stuck or bounced).
    std::uint64_t collisions() const { return mCollisions; }
    const Deaths& deaths() const { return mDeaths; }
    std::uint64_t totalDied() const { return mDeaths.total(); }

private:
    SimulationState stateWithoutParticles() const;
    void advance(Population& population, double t0, double t1);
    void age(Population& population, double dt);
    void emit(Population& population, double t0, double t1);
    /// Adds each newborn's emitter's inherit_wind fraction of the wind at `time` to its velocity.
    void inheritWind(Population& population, std::size_t first, double time);
    void collide(Population& population);
    void reap(Population& population);

    SceneDef mScene;
    FrameClock mClock;
    std::vector<Population> mPopulations;
    Births mBirths;                      // scratch, reused every step
    std::vector<float> mBirthDurations;  // scratch: each newborn's part of the step, s
    std::vector<std::uint8_t> mDead;     // scratch
    std::vector<std::uint8_t> mKilled;   // scratch: killed by a collision this step
    std::uint64_t mCollisions = 0;
    std::int64_t mFrame = 0;
    Deaths mDeaths;
};

}  // namespace windfx
