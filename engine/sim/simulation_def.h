#pragma once
// What a simulation is made of: the wind, the emitters and the kind of particle each makes, each
// kind's integrator and collisions, the forces, the time stepping and the domain. It is what a
// preset becomes (engine/scene/ builds it) without anything about files or frames to write: a
// test, a benchmark or another host can build one directly.
#include <cstdint>
#include <string>
#include <vector>

#include "core/vec3.h"
#include "emitters/emitter.h"
#include "engine/sim/kinds/dust_kind.h"
#include "engine/sim/kinds/leaf_kind.h"
#include "engine/sim/kinds/smoke_kind.h"
#include "engine/sim/particles/forces.h"
#include "engine/sim/particles/particle_kind.h"
#include "engine/sim/schemes/step_controller.h"
#include "fields/wind_field.h"

namespace windfx {

/// An emitter and the kind of particle it makes.
struct EmitterEntry {
    ParticleKind kind = ParticleKind::Smoke;
    EmitterDef def;
};

struct SimulationDef {
    double fps = 24.0;  // frames per second: the times the simulation lands on
    int substeps = 4;   // the user's cap on the step: Δt ≤ 1 / (fps · substeps)
    std::uint64_t seed = 1;
    std::uint64_t maxParticles = 100'000'000;  // live particles at most; births beyond are dropped
    SmokeDef smoke;
    DustDef dust;
    LeafDef leaves;
    TimeStepSettings timeStep;
    WindField wind;
    std::vector<EmitterEntry> emitters;  // their order numbers the emitters (ids, groups, forces)
    ForcesDef forces;                    // [[attractor]] and [[spring]]: felt by second-order kinds
    Vec3d domainMin{-10.0, -10.0, 0.0};  // m
    Vec3d domainMax{10.0, 10.0, 10.0};   // m
    bool killOutsideDomain = true;
    // [cache] hit_attributes: the particles keep each frame's last hit (ParticleSet::tracksHits).
    bool recordHits = false;

    std::string describe() const;
};

}  // namespace windfx
