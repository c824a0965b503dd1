#pragma once
// The unit of work of second-order integration: a chunk of at most kMotionChunk particles,
// their state as spans into the population's columns, and per-chunk scratch on the stack.
#include <cstddef>
#include <cstdint>

#include "core/vec3.h"

namespace windfx {

/// Particles per parallel task; every scratch buffer of a step holds this many.
inline constexpr std::size_t kMotionChunk = 256;

/// A 3-vector per particle of a chunk (stack scratch).
template <class T>
struct ChunkVec3 {
    T x[kMotionChunk], y[kMotionChunk], z[kMotionChunk];
    Vec3Span<T> span(std::size_t n) { return {x, y, z, n}; }
    Vec3Span<const T> cspan(std::size_t n) const { return {x, y, z, n}; }
};

/// A 3×3 matrix per particle of a chunk, as nine arrays (column[3i+k][p] = M_ik at particle p).
template <class T>
struct ChunkJacobian {
    T values[9][kMotionChunk];
    T* columns[9] = {values[0], values[1], values[2], values[3], values[4], values[5], values[6], values[7], values[8]};
};

/// The second-order state of the particles of one chunk.
template <class T>
struct MotionChunk {
    Vec3Span<T> x;           // m
    Vec3Span<T> v;           // m/s; between frames of a staggered scheme, at half steps
    T* lastDrift = nullptr;  // staggered schemes: each particle's last position step, s (0 = in sync)
    std::size_t first = 0;   // index of the chunk's first particle in its population
    std::size_t size() const { return x.size; }
};

/// How far the particles of a chunk step and when their stages are sampled: either all by
/// `duration` from `time`, or each by its own durations[i] (newborns finishing the step they
/// were born in) with every stage sampled at `time`.
template <class T>
struct StepSpan {
    double time = 0.0;
    T duration = 0;
    const T* durations = nullptr;

    T h(std::size_t i) const { return durations ? durations[i] : duration; }
    /// The time of a stage at fraction c of the step.
    double at(double c) const { return durations ? time : time + c * double(duration); }
};

/// What the implicit solves of a step did, summed over particles (integers, so the totals are
/// the same whatever order chunks finish in).
struct SolveCounts {
    std::uint64_t solves = 0;       // particle solves
    std::uint64_t iterations = 0;   // Newton iterations, summed over particles
    std::uint64_t unconverged = 0;  // solves that hit the iteration cap or went non-finite

    void add(const SolveCounts& o) { solves += o.solves, iterations += o.iterations, unconverged += o.unconverged; }
};

}  // namespace windfx
