#pragma once
// The resume state of a run: a small binary sidecar next to the cache, holding everything
// SimulationState holds at the last frame written — every particle column at full precision
// (positions, velocities, a staggered scheme's drift and half-step velocities, leaves' orient and
// spin), per cohort each emitter's births so far and its step controller's last step, each integrator's
// counters (the Brownian step number) — with a fingerprint of the command that made it and the
// first frame that run wrote, so a resume only trusts frames it wrote. It is written atomically
// after every frame's files, so it never claims a frame that is not on disk.
//
// Layout (little-endian): "WFXSTATE", version u32, 0 u32, fingerprint u64, first frame i64,
// frame i64, time f64,
// collisions u64, obstacle count u32 and hits per obstacle u64 each, five death counts u64, cohorts u32, shard rank u32 and count u32, population
// count u32; per population kind u32, drift u8, rotation u8, appearance u16 (0: the pscale and colour
// columns are stored; 1: not, the simulation finds them from the ids), cohort count u64 and per
// cohort its index u32, particle count u64, emitter count u64 and births u64 each, previous step
// f64, integrator word count u64 and the words; then the population's particle count u64 and
// each column's raw values in ParticleSet::forEachColumn order (the cohorts' particles one after
// the other) but the hit columns, which hold only the frame's hits and are cleared before the next
// (a restored state has none: Simulation::restoreState); last a Digest (core/digest.h) of all
// bytes before it.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

#include "core/atomic_file.h"
#include "engine/sim/simulation.h"

namespace windfx {

/// Where a run writing frames to `pattern` keeps its state: a hidden file in the first folder
/// without a frame number, named after the rest of the pattern so two patterns never share one:
/// "cache/.smoke.####.vdb.state" for "cache/smoke.####.vdb", "shot/.####_smoke.vdb.state" for
/// "shot/####/smoke.vdb".
std::filesystem::path stateFilePath(const std::string& pattern);

/// A saved state and the first frame of the run that wrote it: its frames go from firstFrame to
/// state.frame, and a resumed run keeps that first frame.
struct SavedRun {
    SimulationState state;
    std::int64_t firstFrame = 0;
};

/// Writes atomically; throws RuntimeError naming the file on any I/O failure.
void writeStateFile(const std::filesystem::path& path, const SimulationState& state, std::int64_t firstFrame,
                    std::uint64_t fingerprint);
/// The same bytes, forced to disk but not yet in place: commit() once the frame's files are.
std::unique_ptr<StagedFile> stageStateFile(const std::filesystem::path& path, const SimulationState& state,
                                           std::int64_t firstFrame, std::uint64_t fingerprint);

/// Reads a state written by writeStateFile. A missing, truncated or corrupted file, or one whose
/// fingerprint differs from `fingerprint` (another preset, seed or cache options), throws
/// InputError naming the file and what is wrong.
SavedRun readStateFile(const std::filesystem::path& path, std::uint64_t fingerprint);

}  // namespace windfx
