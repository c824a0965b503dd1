#pragma once
// The part files of a run split into shards (`windfx run --shard R/N`, docs/SCALING.md) and their
// merge into the whole run's frames (`windfx merge`).
//
// A part file is an ordinary point frame, `name.####.part-R-of-N.vdb`, but lossless: z up, every
// attribute in the float codec, and a power-of-two voxel size, with which P's offset in its voxel
// keeps every bit of P (CacheOptions::exactPositions). Its metadata says which shard it is and how
// the whole run writes its frames (`merge_cache`: the preset's [cache] codecs, voxel size and up
// axis; `merge_emitters`: the emitter names in preset order; `merge_density`: whether the run
// asked for density). The merge reads the N parts back into exactly the particles the shards
// simulated — the whole run's particles, since shards are unions of cohorts (engine/sim/cohort.h) —
// and writes them as the whole run writes a frame: its points are the whole run's, bit for bit.
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "emitters/shard.h"
#include "engine/cache/cache_options.h"

namespace windfx {

/// How a shard writes its part frames, whatever the preset's [cache] says.
CacheOptions partCacheOptions(const CacheOptions& run);

/// The file metadata a part carries for the merge (FrameMetadata::extra).
std::vector<std::pair<std::string, std::string>> partMetadata(Shard shard, const CacheOptions& run,
                                                              const std::vector<std::string>& emitterNames,
                                                              bool density);

/// What merging one frame did.
struct MergedFrame {
    std::int64_t frame = 0;
    std::uint32_t parts = 0;  // N
    std::uint64_t points = 0;
    std::vector<std::filesystem::path> partFiles;
    std::vector<std::filesystem::path> written;  // the merged frame, then its density when written
};

/// Merges frame `frame` of the run whose `--out` was `pattern`: reads every part
/// (partFramePattern), checks that they are the N parts of one run at one frame, and writes the
/// whole frame (and its density when the run asked for it) atomically. Throws InputError naming
/// the file when a part is missing, corrupt, or of another run.
MergedFrame mergeFrame(const std::string& pattern, std::int64_t frame);

/// The frames of `pattern` that have part files, ascending (the folder holding the files must not
/// itself be numbered; otherwise give the frames).
std::vector<std::int64_t> framesWithParts(const std::string& pattern);

}  // namespace windfx
