#pragma once
// Validating a whole cache (`windfx inspect DIR --check`): the folder's frame sequences
// (cache_sequence.h) are read one frame at a time, fully (no delayed loading), and each is held
// to the cache contract of frame_writer.h:
//
//   check              what is a problem
//   missing_frame      a gap between a sequence's first and last frame
//   duplicate_frame    two files with one frame number (smoke.1.vdb and smoke.0001.vdb)
//   unreadable         a file OpenVDB cannot read (corrupt, truncated)
//   no_points          no PointDataGrid `points` in a frame of a sequence whose other frames
//                      have one (a sequence with no point grid at all holds volumes: no problem)
//   no_grids           a file with no grid
//   metadata           frame, time, fps, seed, preset, up_axis or windfx_version missing; fps,
//                      seed, preset, up_axis or windfx_version unlike the sequence's first frame;
//                      `frame` unlike the number in the file name; time ≠ frame / fps
//   attributes         P, v, id, age, life, pscale or Cd missing; id not an integer; the grid's
//                      point_count metadata unlike its points; some of the hit attributes (hitpos,
//                      hitnml, hitv, hittime) without the others
//   hit_time           a hittime neither −1 (no hit) nor in the frame's span [time − 1/fps, time]
//   non_finite         a NaN or infinity in any floating-point attribute (P, v, age, life, pscale,
//                      Cd, orient, w, …) or in a float or vector grid (`density`, `vel`)
//   negative_density   a value < 0 in a grid named `density` or of the fog-volume class
//   age_range          age < 0 or age > life
//   duplicate_id       an id twice in one frame
//   reappearing_id     an id that was alive before but absent from the previous frame
//   age_step           a surviving particle whose age did not grow by (frame gap) / fps
//   newborn_age        a new id older than the time since the previous frame
//
// and `stale_temporary` is a warning, not a problem: a `.NAME.tmp-PID` left by a killed writer.
//
// Why a high-water mark finds reappearing ids while holding only two frames: ids are (emitter,
// birth index) packed (particleId in emitters/births.h) and each emitter gives its births
// increasing indices, so every id born by frame f has an index at most the largest index of its
// emitter seen up to f. A new id in frame f + 1 at or below that mark was born by frame f, is
// alive at f + 1, so it was alive at f too — and f did not have it. Particles may die at any time
// (age, domain, collisions): a vanished id is never a problem by itself.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace windfx {

/// Ages are floats accumulated step by step, then perhaps written at half precision (the `trnc`
/// codec): a survivor's age step may differ from gap / fps by this much (s) …
inline constexpr double kAgeStepTolerance = 0.02;  // × 1 / fps
/// … plus this fraction of its age (float accumulation, and 2⁻¹¹ for half floats).
inline constexpr double kAgeRoundingFloat = 1e-4;
inline constexpr double kAgeRoundingHalf = 2e-3;
/// `time` may differ from frame / fps by this fraction of max(1 s, frame / fps).
inline constexpr double kTimeTolerance = 1e-9;

struct CacheIssue {
    std::string file;
    std::optional<std::int64_t> frame;
    std::string check;  // the check's name in the table above, e.g. "missing_frame"
    std::string message;

    /// "file:frame: message" (or "file: message" without a frame number), as the report prints it.
    std::string describe() const;
};

struct SequenceSummary {
    std::string pattern;  // e.g. cache/smoke.####.vdb
    std::optional<std::int64_t> first, last;
    std::size_t files = 0;
    bool points = false;  // some frame holds a `points` grid
    std::uint64_t minPoints = 0, maxPoints = 0;
    std::vector<std::string> grids;  // names of the other grids seen, sorted
};

struct CacheCheckReport {
    std::string path;
    std::size_t frames = 0;  // files checked
    std::vector<SequenceSummary> sequences;
    std::vector<CacheIssue> problems;  // in sequence order, each sequence's by frame
    std::vector<CacheIssue> warnings;

    bool valid() const { return problems.empty(); }
    /// "N frames in K sequences, M problems" (", W warnings" when there are any).
    std::string summary() const;
};

/// Checks a cache folder (every sequence in it) or one .vdb file. Throws InputError when the path
/// does not exist, is neither a folder nor a .vdb file, or is a folder without .vdb files.
CacheCheckReport checkCache(const std::filesystem::path& path);

}  // namespace windfx
