#pragma once
// Particles meet the wind's obstacles (sphere, box, ground, level set; fields/obstacles.h), still
// or moving, and none passes through one or is left inside. Every step is tested along its path:
// each particle's segment from where it was at the step's start to where it is at its end, taken
// into each obstacle's own frame (its rest pose at both ends), so the test sees the particle's
// motion relative to the obstacle's however fast either moves (a swept test: exact for spheres,
// boxes and the ground, a conservative march along the distance for level sets). At the first
// surface the path meets, the particle is killed, stuck or bounced by its kind's response, and
// put just outside the surface where that point of the obstacle is at the step's end; bounce and
// friction act on its velocity relative to the surface's there. A particle still inside any
// obstacle at the end (born inside one, or pushed into a neighbour) is pushed out the nearest way.
// The air already flows around obstacles; this catches what inertia and the integration's steps
// carry through, and what a moving obstacle sweeps over.
//
// Preset keys, in [smoke], [dust] and [leaves]:
// | key         | type   | default (smoke, dust, leaves) | range                    | meaning                     |
// |-------------|--------|-------------------------------|--------------------------|-----------------------------|
// | collision   | string | "bounce" for all              | none, kill, stick, bounce| what a particle that meets a surface does |
// | restitution | number | 0, 0.2, 0.1                   | [0, 1]                   | normal speed kept by a bounce, relative to the surface |
// | friction    | number | 0, 0.4, 0.8                   | [0, 1]                   | tangential speed lost by a bounce, relative to the surface (and, for leaves, spin) |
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

/// The obstacles over one step: where each was at its start and is at its end (the same list
/// posed twice, WindField::posedObstacles), and where each particle was at the start.
struct ObstacleStep {
    const std::vector<Obstacle>& start;
    const std::vector<Obstacle>& end;
    double t0, t1;               // s
    Vec3Span<const float> from;  // particle i's position at t0 (a newborn's where it was born)
};

/// Where and when particle i last met a surface in this call (Houdini's hit attributes).
struct CollisionHit {
    std::size_t particle;
    std::size_t obstacle;   // index into the step's lists
    Vec3d position;         // hitpos, m
    Vec3d normal;           // hitnml, outward
    Vec3d surfaceVelocity;  // hitv: the obstacle's velocity there and then, m/s
    double time;            // hittime, s
};

/// Resolves particles [0, size) against the obstacles over the step: `killed[i]` = 1 for those the
/// response kills (the others end outside every obstacle, their velocity changed when
/// `hasVelocity`). Adds each obstacle's hits to `hitsPerObstacle` (sized to the obstacles) and,
/// when `hits` is non-null, appends one CollisionHit per particle that met a surface, in particle
/// order. Returns the number of particles that met one.
std::uint64_t resolveCollisions(const ObstacleStep& step, const CollisionDef& def, bool hasVelocity,
                                ParticleSet& particles, std::vector<std::uint8_t>& killed,
                                std::vector<std::uint64_t>& hitsPerObstacle, std::vector<CollisionHit>* hits = nullptr);

}  // namespace windfx
