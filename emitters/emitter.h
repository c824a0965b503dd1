#pragma once
// An emitter: where (emitter_shape.h), when (emission_schedule.h: a constant or keyframed rate
// between start and stop times, plus bursts) and how particles are born — lifetime, size, and an
// initial velocity (a speed along a direction, spread in a cone).
//
// Particle k is born when the expected count E(t) reaches k + 1, so fractional remainders carry
// from one step to the next, births are spread through the step at their exact times, not bunched
// at its start, and no birth depends on the step schedule. Randomness is counter-based on
// (seed, emitter index, particle index): see counter_rng.h.
//
// Preset table [[emitter]] (shape keys in emitter_shape.h; `kind` in engine/scene/scene.h)
// | key             | type   | unit | default   | range      | meaning                          |
// |-----------------|--------|------|-----------|------------|----------------------------------|
// | name            | string | —    | "emitter" |            | name of the emitter              |
// | rate            | number | 1/s  | 1000      | [0, 1e8]   | births per second                |
// | rate_keys       | [[t, r], …] | s, 1/s | —    | t ≥ 0 increasing, r in [0, 1e8] | keyframed rate, linear between keys; replaces rate |
// | start           | number | s    | 0         | ≥ 0        | emission begins                  |
// | stop            | number | s    | never     | > start    | emission ends                    |
// | bursts          | [[t, n], …] | s, — | none  | t ≥ 0, n whole in [0, 1e8] | n particles born at time t |
// | lifetime        | number | s    | 2.0       | > 0        | mean lifetime                    |
// | lifetime_spread | number | —    | 0.0       | [0, 1)     | lifetime uniform in mean·(1 ± s) |
// | pscale          | number | m    | 0.05      | > 0        | mean particle radius             |
// | pscale_spread   | number | —    | 0.0       | [0, 1)     | pscale uniform in mean·(1 ± s)   |
// | color           | vec3   | —    | [1, 1, 1] | [0, 1e3]   | colour Cd (linear RGB)           |
// | color_spread    | number | —    | 0.0       | [0, 1)     | brightness uniform in Cd·(1 ± s) |
// | direction       | vec3 or "normal" | — | [0, 0, 1] | ≠ 0 | axis of the initial velocity; "normal": the shape's outward normal at each birth (sphere, disc, level_set) |
// | speed           | number | m/s  | 0         | [0, 1e4]   | initial speed along it           |
// | speed_spread    | number | —    | 0         | [0, 1)     | speed uniform in speed·(1 ± s)   |
// | cone_angle      | number | deg  | 0         | [0, 180]   | directions uniform in this cone about the axis |
// | inherit_wind    | number | —    | 0         | [0, 1]     | fraction of the wind added at birth (second-order kinds) |
// | center_keys     | [[t, [x, y, z]], …] | s, m | none | t increasing, finite | the rest centre's path (core/motion_track.h) |
// | rotation_keys   | [[t, [ax, ay, az], a], …] | s, —, ° | none | t increasing, axis ≠ 0 | the turn about that centre |
// | inherit_velocity | number | —   | 0         | [0, 1]     | fraction of the emitter's own velocity at the birth point added (second-order kinds) |
//
// A moving emitter is its shape in the rest pose carried by a rigid motion (core/motion_track.h)
// about the shape's rest centre (shapeRestCentre). Each birth is placed where the emitter was at
// its own birth time, and its initial velocity is turned with it, so a moving emitter leaves an
// even trail whatever the steps. Smoke ignores inherit_velocity as it does speed: it moves with
// the wind from birth.
//
//   [[emitter]]
//   shape = "sphere"
//   center = [0.0, 0.0, 0.5]
//   radius = 0.25
//   rate = 4000
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "core/motion_track.h"
#include "core/vec3.h"
#include "emitters/births.h"
#include "emitters/emission_schedule.h"
#include "emitters/emitter_shape.h"
#include "emitters/particle_appearance.h"
#include "emitters/shard.h"

namespace windfx {

class PresetTable;

struct EmitterDef {
    std::string name = "emitter";
    EmitterShape shape = SphereShape{};
    double rate = 1000.0;                                   // particles per second, when rateKeys is empty
    std::vector<RateKey> rateKeys;                          // a keyframed rate instead
    double start = 0.0;                                     // s
    double stop = std::numeric_limits<double>::infinity();  // s
    std::vector<Burst> bursts;

    double lifetime = 2.0;           // s
    double lifetimeSpread = 0.0;     // fraction of lifetime
    double pscale = 0.05;            // m
    double pscaleSpread = 0.0;       // fraction of pscale
    Vec3d color{1.0, 1.0, 1.0};      // Cd
    double colorSpread = 0.0;        // fraction of the brightness
    Vec3d direction{0.0, 0.0, 1.0};  // unit
    bool alongNormal = false;        // direction = "normal": the shape's outward normal at each birth
    double speed = 0.0;              // m/s
    double speedSpread = 0.0;        // fraction of speed
    double coneAngle = 0.0;          // degrees
    double inheritWind = 0.0;        // fraction of the wind at the birth position
    MotionTrack motion;              // the rigid motion of the shape about its rest centre
    double inheritVelocity = 0.0;    // fraction of the emitter's own velocity at the birth position

    EmissionScheduleDef schedule() const;
};

/// `presetDirectory` resolves a relative level-set `file` (see parseEmitterShape).
EmitterDef parseEmitterDef(const PresetTable& table, const std::string& presetDirectory = "");

/// The emitters' particles' pscale and colour, found from their ids: `emitters` in their index
/// order, `seed` the run's.
ParticleAppearance particleAppearance(const std::vector<const EmitterDef*>& emitters, std::uint64_t seed);

/// The emitter's state between steps: births so far.
struct EmitterState {
    std::uint64_t born = 0;
};

class Emitter {
public:
    /// `shard` picks the births this emitter makes (shard.h); the default makes them all.
    Emitter(const EmitterDef& def, std::uint32_t index, std::uint64_t seed, Shard shard = {});

    /// Appends to `out` every particle of its shard born in (t0, t1]; state().born counts every
    /// birth index passed, owned or not, so it means the same in every shard.
    void emit(double t0, double t1, Births& out);

    const EmitterDef& def() const { return mDef; }
    const EmitterState& state() const { return mState; }
    /// Continues from a saved state (a resumed run): the next birth is number state.born.
    void restoreState(const EmitterState& state) { mState = state; }
    std::uint32_t index() const { return mIndex; }
    std::string describe() const;

private:
    EmitterDef mDef;
    EmissionSchedule mSchedule;
    std::uint32_t mIndex;
    std::uint64_t mSeed;
    Shard mShard;
    EmitterState mState;
};

}  // namespace windfx
