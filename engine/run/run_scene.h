#pragma once
// The frame loop of `windfx run`, for the CLI, the benchmarks, the tests and other hosts alike:
// simulate a scene frame by frame, hand each frame to the background writer (or, with low memory,
// lend it the particles themselves), continue from a resume state, stop cleanly between frames
// when asked, and write a shard's part files. Per frame:
//   advance → wait for the writer (one frame in flight) → capture → submit → report
// Everything the settings name is checked before any file is touched (InputError); a write
// error surfaces at the next frame as a RuntimeError, the frames before it whole and resumable.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "emitters/shard.h"
#include "engine/run/state_schedule.h"
#include "engine/scene/scene.h"
#include "engine/sim/simulation.h"

namespace windfx {

struct RunSettings {
    SceneDef scene;          // the preset with the command's overrides (seed, scale, up axis, frames)
    std::string pattern;     // where the points go, with ####; empty = cache/<name>.####.vdb
    Shard shard;             // the share of the cohorts to simulate; {} = the whole run
    int threads = 0;         // worker threads; 0 = all cores
    bool density = false;    // also write each frame's smoke and dust as a fog volume
    bool wind = false;       // also write each frame's wind over the [domain]
    bool resume = false;     // continue from the resume state when there is one
    bool lowMemory = false;  // write from the particles themselves, the simulation waiting
    // Under MPI with merged frames: the whole frames of this pattern stand for parts already merged
    // when a resume checks what is on disk.
    std::string mergedPattern;
    // The resume state is saved once the time since the last save is this many times what it
    // took (engine/run/state_schedule.h); 0 saves it at every frame.
    double stateSaveRatio = StateSchedule::kRatio;
};

/// What the loop reports after each frame.
struct FrameDone {
    std::int64_t frame = 0;
    std::int64_t done = 0, total = 0;  // frames simulated by this run, of those it will simulate
    std::size_t particles = 0;
    std::string steps;  // "smoke:4 dust:6": the substeps each kind took
};

struct RunObserver {
    std::function<void(const std::string&)> note;      // "resuming after frame 12 (…)"; may be empty
    std::function<void(std::int64_t frames)> started;  // before the first frame, with how many follow
    std::function<void(const FrameDone&)> frameDone;   // may be empty
    std::function<bool()> stopRequested;               // asked between frames; may be empty
};

struct RunResult {
    std::string pattern;  // the points' pattern, as resolved
    std::int64_t firstFrame = 0, lastFrame = 0;
    std::int64_t resumedAfter = -1;  // the frame a resume continued from; -1 = not resumed
    bool alreadyComplete = false;    // the resume state was at the last frame: nothing was simulated
    std::int64_t frame = 0;          // the last frame simulated
    bool stopped = false;            // stopRequested ended the run before lastFrame
    std::int64_t written = 0;        // frames written by this run
    std::vector<std::string> files;  // every frame file written, in order
    std::uint64_t steps = 0;         // every kind's substeps, summed over the frames
    int threads = 0;
    double seconds = 0.0, writerBusy = 0.0, waitedForWriter = 0.0;
    // The simulation at the end.
    std::uint64_t maxParticles = 0;  // [scene] max_particles
    std::size_t live = 0;
    std::uint64_t born = 0;
    DeathCounts deaths;
    std::uint64_t collisions = 0;  // particles that met an obstacle (a particle once per step)
    struct ObstacleHits {
        std::string shape;  // "sphere", "box", "ground", "level_set"
        bool moving = false;
        std::uint64_t hits = 0;  // Simulation::hitsPerObstacle: they add up to collisions
    };
    std::vector<ObstacleHits> obstacles;  // in the wind's obstacle order
    std::vector<ParticleKind> kinds;
    FrameStats lastFrameStats;
};

/// Runs the scene's frames as `settings` say. Throws InputError for bad settings before any file is
/// touched, RuntimeError for a failed write (naming the file, telling to resume).
RunResult runScene(RunSettings settings, const RunObserver& observer = {});

/// After every rank of an MPI run has simulated its last frame: rank `rank` of `ranks` merges frames
/// first + k·ranks + rank of the run whose points went to `pattern` and deletes their parts; a frame
/// merged before a resume is skipped. Returns the frames merged.
std::vector<std::int64_t> mergeFramesOfRank(const std::string& pattern, std::int64_t first, std::int64_t last,
                                            std::uint32_t rank, std::uint32_t ranks);

}  // namespace windfx
