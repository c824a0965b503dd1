#pragma once
// What a point frame is, apart from how it is built: its file metadata, its point groups, and the
// groups of particle columns a writer reads in turn (so a caller that owns the columns can free
// each group as soon as it has been written). The writer (frame_writer.h), the reader
// (frame_reader.h), the part files and the merge (shard_parts.h) share it.
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace windfx {

struct FrameMetadata {
    std::int64_t frame = 0;
    double time = 0.0;  // s
    double fps = 24.0;
    std::uint64_t seed = 0;
    std::string preset;
    std::string substeps;  // steps each kind took in this frame, e.g. "smoke:4 dust:6"; "" = not written
    // More string metadata: a sharded run's part files carry what `windfx merge` needs.
    std::vector<std::pair<std::string, std::string>> extra;
};

/// One entry of a file's metadata as text: its name, OpenVDB type name and value.
struct MetadataEntry {
    std::string name, type, value;
};

/// Point groups of a frame: one per set (its particle kind's name) and one per emitter (its name,
/// indexed by the particles' `emitter` column).
struct FrameGroups {
    std::vector<std::string> setNames;
    std::vector<std::string> emitterNames;
};

/// The columns writeFrame has finished reading, in the order it reads them: a caller that owns
/// the sets (the background writer's copy) may free them then, so the copy shrinks while the
/// grid grows instead of both being whole at once.
enum class FrameColumns {
    Positions,   // px py pz
    Velocities,  // vx vy vz
    Ids,         // id (released with the emitters, which are found from it)
    Scalars,     // age life pscale
    Colours,     // cr cg cb
    Rotations,   // qw qx qy qz wx wy wz
    Hits,        // hitpx … hittime
    Emitters,    // the emitters of the ids (read last, by the groups)
};
using ColumnsWritten = std::function<void(FrameColumns)>;

}  // namespace windfx
