#pragma once
// What lets a killed or stopped run continue where it was (`--resume`, docs/CACHE.md): the
// fingerprint that says a resume state belongs to this command, the state to continue from after
// checking that every frame it claims is on disk, and the clearing of temporaries a killed writer
// left behind.
#include <cstdint>
#include <optional>
#include <string>

#include "engine/cache/state_file.h"
#include "engine/run/frame_outputs.h"
#include "engine/scene/scene.h"

namespace windfx {

/// What makes a run's frames what they are: the preset text (wherever it now lives), the engine,
/// the output patterns and every option that changes a frame. A resumed run must match it.
std::uint64_t runFingerprint(const SceneDef& scene, const FrameOutputs& outputs);

/// Removes the hidden temporaries (`.NAME.tmp-PID`) of this run's files, frames first to last,
/// and of its resume state: left by a killed writer, never frames, only clutter.
void removeStaleTemporaries(const FrameOutputs& outputs, std::int64_t first, std::int64_t last);

/// The saved run to continue, after checking that `firstFrame` begins within its frames and that
/// every frame it claims is on disk (a frame of `mergedPattern` stands for a shard's part merged
/// already, under MPI). nullopt when there is no resume state: the run starts afresh. Throws
/// InputError naming the state or the missing frame otherwise.
std::optional<SavedRun> stateToResume(const FrameOutputs& outputs, std::int64_t firstFrame,
                                      const std::string& mergedPattern = "");

}  // namespace windfx
