#pragma once
// When an emitter's particles are born: a continuous rate (per second), constant or keyframed
// (linear between keys, held before the first and after the last), active in [start, stop), plus
// bursts of a whole number of particles at given times.
//
// The expected count E(t) = ∫ rate + the bursts at or before t is a function of time alone, and
// particle k is born at the first time E reaches k + 1 (timeOfCount). So birth times, and with
// them every birth, are the same whatever steps the simulation takes: fractions carry between
// steps, births inside a step are spread at their exact times, and a burst is born at its time.
#include <cstdint>
#include <limits>
#include <vector>

namespace windfx {

struct RateKey {
    double time = 0.0;  // s
    double rate = 0.0;  // particles per second
};

struct Burst {
    double time = 0.0;        // s
    std::uint64_t count = 0;  // particles born at that instant
};

struct EmissionScheduleDef {
    std::vector<RateKey> rate{{0.0, 1000.0}};               // at least one key, times increasing
    double start = 0.0;                                     // s
    double stop = std::numeric_limits<double>::infinity();  // s
    std::vector<Burst> bursts;                              // times non-decreasing
};

class EmissionSchedule {
public:
    explicit EmissionSchedule(const EmissionScheduleDef& def);

    /// The rate at time t (0 outside [start, stop)), particles per second.
    double rate(double t) const;
    /// E(t): expected births in [0, t], bursts at or before t included.
    double expectedCount(double t) const;
    /// The first time E reaches c (c > 0); +∞ when it never does.
    double timeOfCount(double c) const;

    const EmissionScheduleDef& def() const { return mDef; }

private:
    double continuousCount(double t) const;        // ∫ rate from 0 to t
    double continuousTimeOfCount(double c) const;  // its inverse (first time it reaches c)

    EmissionScheduleDef mDef;
    std::vector<double> mBreaks;      // where the rate's formula changes: keys, start, stop
    std::vector<double> mCumulative;  // ∫ rate up to each break
};

}  // namespace windfx
