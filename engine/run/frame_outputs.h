#pragma once
// Everything a run writes for one frame: the point frame, the density and wind grids when asked
// for, and, when the run's StateSchedule says so, the resume state, written first (while the whole
// copy is at hand) but put in place last, so the state never names a frame whose files are not all
// on disk. The writer thread calls it with the frame's copy of the state.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "engine/cache/frame_writer.h"
#include "engine/run/state_schedule.h"
#include "engine/scene/scene.h"
#include "engine/sim/simulation.h"

namespace windfx {

struct FrameOutputs {
    std::string points;                        // pattern with ####
    std::string density;                       // fog-volume pattern; empty = not written
    std::string wind;                          // wind-grid pattern; empty = not written
    std::filesystem::path state;               // the resume state; empty = not written
    std::uint64_t fingerprint = 0;             // of the command, stored in the state
    std::int64_t firstFrame = 0;               // of the run (kept through resumes), stored in the state
    FrameGroups groups;                        // the point groups: each kind, each emitter
    std::optional<CacheOptions> pointOptions;  // how the points are written when not as [cache] says (a shard's parts)

    /// The patterns of the frame files (points, then density and wind when written).
    std::vector<std::string> framePatterns() const;
};

/// Writes frame state.frame's files, leaving the state whole: for the simulation's own particles
/// lent with --low-memory (Simulation::lendState), which go back to it afterwards. With `schedule`, the resume state is
/// written first (all columns at hand), put in place after the frame's files, and the time it took
/// told to the schedule. `released`, when given, is called once the state is read no more (the
/// point frame's values are all in its file's stream): the flush, the renames and the wind grid
/// come after. Throws RuntimeError naming the file on an I/O failure.
void writeFrameOutputs(const FrameOutputs& outputs, const SimulationState& state, const FrameMetadata& metadata,
                       const SceneDef& scene, StateSchedule* schedule, const std::function<void()>& released = {});
/// The same, consuming the state: each group of its particle columns is freed once the point frame
/// has read it, so the run's copy in flight shrinks while the next frame simulates beside it.
void writeFrameOutputs(const FrameOutputs& outputs, SimulationState&& state, const FrameMetadata& metadata,
                       const SceneDef& scene, StateSchedule* schedule, const std::function<void()>& released = {});
/// The resume state alone, of a frame whose files are already written: a run that stops saves it.
void saveRunState(const FrameOutputs& outputs, const SimulationState& state, StateSchedule& schedule);

}  // namespace windfx
