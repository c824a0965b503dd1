#pragma once
// A cohort: the particles of a fixed share of every emitter's births (emitters/shard.h deals
// them), with everything that moves them. Particles never interact except partner pairs, which
// share a cohort, so a cohort takes its own time steps from its own particles' limits
// (step_controller.h) and its particles are the same, bit for bit, whichever other cohorts run beside
// it: in one process, or split by cohort over processes and machines (`windfx run --shard R/N`,
// MPI ranks). That is what makes a sharded run exact; a cohort's smaller share of the particles
// also lets it take larger steps where its own particles allow, while every particle's own limit
// still bounds the steps it takes.
#include <cstdint>
#include <memory>
#include <vector>

#include "emitters/emitter.h"
#include "emitters/shard.h"
#include "engine/sim/kinds/kind_integrator.h"
#include "engine/sim/particles/collisions.h"
#include "engine/sim/particles/particle_kind.h"
#include "engine/sim/particles/particle_set.h"
#include "engine/sim/schemes/step_controller.h"

namespace windfx {

/// The particles of one kind in one cohort with everything that moves them.
struct Population {
    ParticleKind kind;
    ParticleSet particles;
    std::vector<Emitter> emitters;  // the kind's emitters, each making the cohort's births only
    std::unique_ptr<KindIntegrator> integrator;
    StepController controller;
    CollisionDef collision;
    int stepsLastFrame = 0;  // substeps of the last frame
};

/// Deaths so far, by cause; a non-finite particle is removed, never written.
struct DeathCounts {
    std::uint64_t age = 0;        // age reached life
    std::uint64_t outside = 0;    // left the [domain]
    std::uint64_t nonFinite = 0;  // position or velocity became NaN or infinite
    std::uint64_t collision = 0;  // met an obstacle with collision = "kill"
    std::uint64_t dropped = 0;    // born while the cohort's share of max_particles were alive: never simulated
    std::uint64_t total() const { return age + outside + nonFinite + collision + dropped; }
    void add(const DeathCounts& o)
    {
        age += o.age, outside += o.outside, nonFinite += o.nonFinite, collision += o.collision, dropped += o.dropped;
    }
};

struct Cohort {
    std::uint32_t index = 0;                     // in [0, [time_step] cohorts)
    std::vector<Population> populations;         // kind order (smoke, dust, leaves), kinds some emitter uses
    std::uint64_t maxParticles = 0;              // the cohort's share of [scene] max_particles
    std::uint64_t collisions = 0;                // since the simulation started or was restored
    std::vector<std::uint64_t> hitsPerObstacle;  // the same, per obstacle
    DeathCounts deaths;                          // since the simulation started or was restored

    std::size_t particleCount() const
    {
        std::size_t n = 0;
        for (const Population& p : populations) n += p.particles.size();
        return n;
    }
};

/// The cohorts a shard of a run simulates: they go round the shards, so every shard gets
/// ⌊cohorts / count⌋ or one more.
constexpr bool ownsCohort(Shard shard, std::uint32_t cohort)
{
    return shard.count <= 1 || cohort % shard.count == shard.rank;
}

/// Cohort c's share of a cap: the cap split as evenly as whole particles allow.
constexpr std::uint64_t cohortShare(std::uint64_t total, std::uint32_t cohorts, std::uint32_t cohort)
{
    return total / cohorts + (cohort < total % cohorts ? 1 : 0);
}

}  // namespace windfx
