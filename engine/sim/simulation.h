#pragma once
// The simulation loop. The particles are dealt into cohorts (cohort.h) that never meet, advanced
// in parallel; within a cohort each particle kind is a population with its own integrator and
// step controller, so smoke and dust each take the steps their own limits allow; every
// population lands exactly on every frame time. A population's step is a list of stages:
//   limits → choose Δt (step_controller.h) → integrate → age → emit → collide → reap
// integrate moves the particles alive at the start of the step; emit adds the step's newborns
// (second-order kinds with the emitter's initial velocity and a fraction of the wind), each
// advanced from its own birth time to the end of the step; reap removes every particle whose
// age reached its life, that left the domain, or whose state is no longer finite. At the frame time the kind brings v in step with x (smoke: the wind at P;
// staggered schemes: the closing half kick).
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "emitters/shard.h"
#include "engine/sim/cohort.h"
#include "engine/sim/frame_clock.h"
#include "engine/sim/simulation_def.h"
#include "engine/sim/step_scratch.h"

namespace windfx {

/// What one frame did, per kind in kind order.
struct FrameStats {
    std::vector<int> steps;               // substeps per kind: the most any cohort took
    std::uint64_t unconvergedSolves = 0;  // implicit solves that did not converge, all kinds, so far
    std::uint64_t solves = 0;             // implicit solves so far
};

/// One cohort's part of a PopulationState.
struct CohortState {
    std::uint32_t cohort = 0;
    std::uint64_t count = 0;                // its particles, consecutive in PopulationState::particles
    std::vector<std::uint64_t> born;        // birth indices passed, per emitter of the kind in order
    double previousStep = 0.0;              // s, the step controller's last step
    std::vector<std::uint64_t> integrator;  // KindIntegrator::saveState()
};

/// One kind's part of SimulationState: its particles, cohort after cohort in cohort order.
struct PopulationState {
    ParticleKind kind = ParticleKind::Smoke;
    ParticleSet particles;
    std::vector<CohortState> cohorts;
    /// A lent state's particles (Simulation::lendState): the cohorts' own sets in cohort order,
    /// read where they are; `particles` is then empty.
    std::vector<const ParticleSet*> lent;

    /// The sets holding the particles, one after the other: `lent`, or `particles`.
    std::vector<const ParticleSet*> sets() const;
    std::size_t size() const;
    bool tracksDrift() const { return sets().front()->tracksDrift(); }
    bool tracksRotation() const { return sets().front()->tracksRotation(); }
    bool keepsAppearance() const { return sets().front()->keepsAppearance(); }
    bool keepsVelocity() const { return sets().front()->keepsVelocity(); }
};

/// Everything a simulation carries from one frame to the next, copied out at a frame: what the
/// cache writer writes while the next frame runs, and what a resumed run starts from
/// (state_file.h). Restoring it and advancing gives bit for bit what the original run gave.
struct SimulationState {
    std::int64_t frame = 0;
    double time = 0.0;          // s, the frame's time
    std::uint32_t cohorts = 1;  // [time_step] cohorts of the run
    Shard shard;                // the share of the cohorts simulated
    std::uint64_t collisions = 0;
    std::vector<std::uint64_t> hitsPerObstacle;  // in the wind's obstacle order
    DeathCounts deaths;
    std::vector<PopulationState> populations;  // in kind order

    /// Every population's sets, in kind order (a lent state's: every cohort's, kind by kind).
    std::vector<const ParticleSet*> particleSets() const;
    /// The kind of each of particleSets().
    std::vector<ParticleKind> particleSetKinds() const;
    std::size_t particleCount() const;
};

class Simulation {
public:
    /// Simulates the cohorts `shard` owns (cohort.h): all of them by default. Throws InputError
    /// when the scene has fewer cohorts than the shard's count.
    explicit Simulation(SimulationDef def, Shard shard = {});
    // The integrators hold references into the definition: a simulation stays where it was built.
    Simulation(const Simulation&) = delete;
    Simulation& operator=(const Simulation&) = delete;

    /// Runs every cohort from frame() to frame() + 1.
    void advanceFrame();

    /// The frame the state is at: 0 before the first advanceFrame().
    std::int64_t frame() const { return mFrame; }
    double time() const { return mClock.frameTime(mFrame); }
    const SimulationDef& def() const { return mDef; }
    const FrameClock& clock() const { return mClock; }
    Shard shard() const { return mShard; }

    /// The kinds some emitter uses, in kind order (smoke, dust, leaves).
    const std::vector<ParticleKind>& kinds() const { return mKinds; }
    /// The cohorts simulated, in cohort order.
    const std::vector<Cohort>& cohorts() const { return mCohorts; }
    /// Smoke keeps its velocity columns between frames, sampled at each frame's end, instead of
    /// finding v from the wind whenever it is read (wind_velocity.h): 12 bytes a particle more in
    /// the simulation and in a copy of it, one wind sample a particle and frame fewer for whoever
    /// writes the frame. The same frames either way. Call before the first frame.
    void keepSmokeVelocity();
    /// A copy of one kind's particles, cohort after cohort (empty when no emitter has that kind),
    /// with velocity columns of its own: it may outlive the simulation.
    ParticleSet particles(ParticleKind kind) const;
    std::size_t particleCount() const;
    FrameStats lastFrameStats() const;
    /// "smoke:4 dust:6": the substeps each kind took in the last frame (the most of any cohort).
    std::string describeSteps() const;

    /// A copy of the state at the current frame. Its smoke finds v through this simulation's wind
    /// (ParticleSet::windVelocity): it must not be read after the simulation is gone.
    SimulationState captureState() const;
    /// The same into `into`, whose particle columns are reused where they are large enough: for a
    /// copy made every frame (the run's frame in flight).
    void captureState(SimulationState& into) const;
    /// The state at the current frame with no copy of the particles: each population's `lent`
    /// names the cohorts' own sets, for writing a frame with the least memory. It holds while the
    /// simulation stands still; takeBackState ends the loan before it advances.
    SimulationState lendState();
    /// Ends the loan of a state lendState gave at this frame.
    void takeBackState(SimulationState&& state);
    /// Continues from a captured state of a simulation of the same definition and shard. Throws
    /// InputError when the state does not fit (other kinds, emitters, schemes, cohorts or shard).
    void restoreState(SimulationState state);

    /// Births made so far by the cohorts simulated (a shard's own share).
    std::uint64_t totalBorn() const;
    using Deaths = DeathCounts;
    /// Particles that met an obstacle so far (killed, stuck or bounced).
    std::uint64_t collisions() const;
    /// Hits so far on each obstacle, in the wind's order (a particle meeting one in a step is one hit).
    std::vector<std::uint64_t> hitsPerObstacle() const;
    Deaths deaths() const;
    std::uint64_t totalDied() const { return deaths().total(); }

private:
    SimulationState stateWithoutParticles() const;
    void advance(Cohort& cohort, Population& population, StepScratch& scratch, double t0, double t1);
    void emit(Cohort& cohort, Population& population, StepScratch& scratch, double t0, double t1);
    /// Adds each newborn's emitter's inherit_wind fraction of the wind at `time` to its velocity.
    void inheritWind(Population& population, std::size_t first, double time) const;
    void collide(Cohort& cohort, Population& population, StepScratch& scratch, double t0, double t1);
    void reap(Cohort& cohort, Population& population, StepScratch& scratch);
    /// How smoke, which keeps no v between frames, finds it at `time` (wind_velocity.h).
    WindVelocity smokeVelocityAt(double time) const;
    bool mSmokeKeepsVelocity = false;

    SimulationDef mDef;
    FrameClock mClock;
    Shard mShard;
    std::vector<ParticleKind> mKinds;
    std::vector<Cohort> mCohorts;
    std::unique_ptr<StepScratchPool> mScratch = std::make_unique<StepScratchPool>();
    std::shared_ptr<const ParticleAppearance> mAppearance;  // every population's pscale and colour
    std::uint64_t mCollisionsBefore = 0;                    // restored from a saved state; the cohorts count the rest
    std::vector<std::uint64_t> mHitsBefore;
    Deaths mDeathsBefore;
    std::int64_t mFrame = 0;
};

}  // namespace windfx
