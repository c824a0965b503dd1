#pragma once
// Emits particles uniformly inside a ball, at a constant or keyframed rate between start and stop
// times, plus bursts.
//
// Particle k is born when the expected count E(t) (emission_schedule.h) reaches k + 1, so
// fractional remainders carry from one step to the next, births are spread through the step at
// their exact times, not bunched at its start, and no birth depends on the step schedule.
// Randomness is counter-based on (seed, emitter index, particle index): see counter_rng.h.
//
// Preset table [[emitter]] with shape = "sphere"
// | key             | type   | unit | default   | range      | meaning                          |
// |-----------------|--------|------|-----------|------------|----------------------------------|
// | name            | string | —    | "emitter" |            | name of the emitter              |
// | center          | vec3   | m    | [0, 0, 0] |            | centre of the ball               |
// | radius          | number | m    | 0.5       | > 0        | radius of the ball               |
// | rate            | number | 1/s  | 1000      | [0, 1e8]   | births per second                |
// | rate_keys       | [[t, r], …] | s, 1/s | —    | t ≥ 0 increasing, r in [0, 1e8] | keyframed rate, linear between keys; replaces rate |
// | start           | number | s    | 0         | ≥ 0        | emission begins                  |
// | stop            | number | s    | never     | > start    | emission ends                    |
// | bursts          | [[t, n], …] | s, — | none  | t ≥ 0, n whole in [0, 1e8] | n particles born at time t |
// | lifetime        | number | s    | 2.0       | > 0        | mean lifetime                    |
// | lifetime_spread | number | —    | 0.0       | [0, 1)     | lifetime uniform in mean·(1 ± s) |
// | pscale          | number | m    | 0.05      | > 0        | mean particle radius             |
// | pscale_spread   | number | —    | 0.0       | [0, 1)     | pscale uniform in mean·(1 ± s)   |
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

#include "core/vec3.h"
#include "emitters/births.h"
#include "emitters/emission_schedule.h"

namespace windfx {

class PresetTable;

struct SphereEmitterDef {
    std::string name = "emitter";
    Vec3d center{0.0, 0.0, 0.0};                            // m
    double radius = 0.5;                                    // m
    double rate = 1000.0;                                   // particles per second, when rateKeys is empty
    std::vector<RateKey> rateKeys;                          // a keyframed rate instead
    double start = 0.0;                                     // s
    double stop = std::numeric_limits<double>::infinity();  // s
    std::vector<Burst> bursts;

    EmissionScheduleDef schedule() const;
    double lifetime = 2.0;        // s
    double lifetimeSpread = 0.0;  // fraction of lifetime
    double pscale = 0.05;         // m
    double pscaleSpread = 0.0;    // fraction of pscale
};

SphereEmitterDef parseSphereEmitterDef(const PresetTable& table);

/// The emitter's state between steps: births so far.
struct EmitterState {
    std::uint64_t born = 0;
};

class SphereEmitter {
public:
    SphereEmitter(const SphereEmitterDef& def, std::uint32_t index, std::uint64_t seed);

    /// Appends to `out` every particle born in (t0, t1].
    void emit(double t0, double t1, Births& out);

    const SphereEmitterDef& def() const { return mDef; }
    const EmitterState& state() const { return mState; }
    std::uint32_t index() const { return mIndex; }
    std::string describe() const;

private:
    SphereEmitterDef mDef;
    EmissionSchedule mSchedule;
    std::uint32_t mIndex;
    std::uint64_t mSeed;
    EmitterState mState;
};

}  // namespace windfx
