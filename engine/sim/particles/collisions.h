#pragma once
// Particles meet the wind's obstacles (sphere, box, ground, level set; fields/obstacles.h): after
// every step each particle inside one is killed, stuck to its surface, or bounced off it, by its
// kind's response, so no particle is left inside an obstacle. The air already flows around
// obstacles; this catches what the integration error and inertia carry through.
//
// Preset keys, in [smoke], [dust] and [leaves]:
// | key         | type   | default (smoke, dust, leaves) | range                    | meaning                     |
// |-------------|--------|-------------------------------|--------------------------|-----------------------------|
// | collision   | string | "bounce" for all              | none, kill, stick, bounce| what a particle inside does |
// | restitution | number | 0, 0.2, 0.1                   | [0, 1]                   | normal speed kept by a bounce |
// | friction    | number | 0, 0.4, 0.8                   | [0, 1]                   | tangential speed lost by a bounce (and, for leaves, spin) |
#include <cstdint>
#include <vector>

#include "engine/sim/particles/particle_set.h"
#include "fields/obstacles.h"

namespace windfx {

enum class CollisionResponse { None, Kill, Stick, Bounce };

struct CollisionDef {
    CollisionResponse response = CollisionResponse::Bounce;
    double restitution = 0.0;  // fraction of the normal speed kept, reversed
    double friction = 0.0;     // fraction of the tangential speed lost
};

/// Resolves particles [0, size) inside any obstacle: `killed[i]` = 1 for those the response kills
/// (the others are moved to the surface, their velocity changed when `hasVelocity`). Returns the
/// number of collisions.
std::uint64_t resolveCollisions(const std::vector<Obstacle>& obstacles, const CollisionDef& def, bool hasVelocity,
                                ParticleSet& particles, std::vector<std::uint8_t>& killed);

}  // namespace windfx
