#pragma once
// A frame of smoke particles for the cache benchmarks, as the simulation hands them to the
// writer: positions over the preset's plume (bench/plume_points.h), v = the wind there at `time`,
// ids 0…n−1 of the first emitter, lifetimes spread as that emitter spreads them, sizes and
// colours found from the ids as a simulation's are (ParticleAppearance: no columns), and each
// particle's age the same fraction `ageFraction` of its life as its plume age is of the longest
// life. Constant columns would compress unrealistically well.
//
// The randomness is counter-based on (seed, emitter 0, index), so a set depends only on the
// scene and n.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "bench/plume_points.h"
#include "emitters/counter_rng.h"
#include "emitters/emitter.h"
#include "engine/scene/scene.h"
#include "engine/sim/kinds/smoke_kind.h"
#include "engine/sim/particles/particle_set.h"

namespace windfx::bench {

inline ParticleSet plumeParticles(const SceneDef& scene, std::size_t n, double time, double ageFraction = 1.0)
{
    ParticleSet particles;
    std::vector<const EmitterDef*> emitters;
    for (const EmitterEntry& e : scene.simulation.emitters) emitters.push_back(&e.def);
    particles.deriveAppearance(
        std::make_shared<const ParticleAppearance>(particleAppearance(emitters, scene.simulation.seed)));
    {
        const PlumePoints<float> points = plumePoints<float>(scene, n);
        particles.resize(n);
        particles.px.assign(points.x.begin(), points.x.end()), particles.py.assign(points.y.begin(), points.y.end());
        particles.pz.assign(points.z.begin(), points.z.end());
        const EmitterDef& source = scene.simulation.emitters.at(0).def;
        const double oldest = source.lifetime * (1.0 + source.lifetimeSpread);  // s
        for (std::size_t i = 0; i < n; ++i) {
            CounterRng rng(/*seed=*/2, /*emitter=*/0, i);
            const double life = source.lifetime * rng.uniform(1.0 - source.lifetimeSpread, 1.0 + source.lifetimeSpread);
            particles.id[i] = static_cast<std::int64_t>(i);
            particles.life[i] = static_cast<float>(life);
            particles.age[i] = static_cast<float>(ageFraction * points.age[i] / oldest * life);
        }
    }
    sampleWind(scene.simulation.wind, particles.positions(), particles.velocities(), time);
    return particles;
}

}  // namespace windfx::bench
