#pragma once
// How the simulation loop (simulation.h) moves the particles of one kind, whatever its order of
// motion. Per step the loop asks beginStep() for the particles' limits, lets its StepController
// choose Δt, then calls step(); newborns finish the step they were born in through
// stepNewborns(); at each frame time finishFrame() brings v in step with x for output.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <span>
#include <utility>
#include <vector>

#include "core/parallel.h"

#include "engine/sim/particles/particle_set.h"
#include "engine/sim/schemes/acceleration_model.h"
#include "engine/sim/schemes/motion_chunk.h"
#include "engine/sim/schemes/scheme_measurement.h"
#include "engine/sim/schemes/step_controller.h"

namespace windfx {

class KindIntegrator {
public:
    virtual ~KindIntegrator() = default;

    /// The scheme's limits for the step controller (nothing for smoke, which has no D or K).
    virtual SchemeLimits schemeLimits() const = 0;
    /// Whether particles need the `drift` column (staggered schemes).
    virtual bool tracksDrift() const { return false; }
    /// Whether particles need the orientation columns (leaves).
    virtual bool tracksRotation() const { return false; }

    /// The limits of the particles as they are at time t, before the step is chosen.
    virtual StepLimits beginStep(ParticleSet& particles, double t) = 0;
    virtual void step(ParticleSet& particles, const Step& step) = 0;
    /// The step, with every particle's position before it written to `start` (the collisions'
    /// swept test). A kind that can write them as it reads them overrides this copy.
    virtual void stepRecordingStart(ParticleSet& particles, const Step& step, Vec3Span<float> start)
    {
        const Vec3Span<const float> p = std::as_const(particles).positions();
        std::copy(p.x, p.x + p.size, start.x);
        std::copy(p.y, p.y + p.size, start.y);
        std::copy(p.z, p.z + p.size, start.z);
        this->step(particles, step);
    }
    /// Particles [first, size) were born inside the step ending at t1: particle first+i moves for
    /// durations[i], with the wind sampled at `time` (mid-step).
    virtual void stepNewborns(ParticleSet& particles, std::size_t first, const float* durations, double time) = 0;
    /// At frame time t: v in step with x, ready to be written.
    virtual void finishFrame(ParticleSet& particles, double t) = 0;

    /// Implicit solves so far (zero for explicit schemes).
    const SolveCounts& solveCounts() const { return mCounts; }

    /// Everything the integrator carries from one frame to the next (solve counts, the counters
    /// that key its randomness), as words, so a resumed run continues bit for bit.
    std::vector<std::uint64_t> saveState() const
    {
        std::vector<std::uint64_t> words{mCounts.solves, mCounts.iterations, mCounts.unconverged};
        saveKindState(words);
        return words;
    }
    /// Takes back what saveState() gave, at the same frame time. Returns false when the words do
    /// not fit this integrator (a state from another preset).
    bool restoreState(std::span<const std::uint64_t> words)
    {
        if (words.size() < 3) return false;
        mCounts = {words[0], words[1], words[2]};
        return restoreKindState(words.subspan(3));
    }

protected:
    virtual void saveKindState(std::vector<std::uint64_t>&) const {}
    virtual bool restoreKindState(std::span<const std::uint64_t> words) { return words.empty(); }

    /// Calls body(chunk, begin, counts) for the particles [first, size) in chunks of kMotionChunk,
    /// in parallel (begin: the chunk's offset from `first`), and adds each chunk's solve counts.
    template <class Body>
    void forEachMotionChunk(ParticleSet& p, std::size_t first, const Body& body)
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

    SolveCounts mCounts;
};

}  // namespace windfx
