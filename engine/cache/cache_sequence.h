#pragma once
// A cache folder's .vdb files as frame sequences. A file's frame number is the last run of digits
// in its name (before a sharded run's ".part-R-of-N" tag: smoke.0012.part-1-of-3.vdb is frame 12
// of smoke.####.part-1-of-3.vdb); the name with that run replaced by '#'s (as many as the shortest run, the padding)
// is its sequence's pattern, like the `####` of `windfx run --out`: smoke.0001.vdb … smoke.0072.vdb
// are frames 1-72 of smoke.####.vdb. Hidden files are not frames, but the hidden temporaries a
// writer leaves when it is killed between writing and renaming (`.NAME.tmp-PID`, see
// temporaryPathFor in atomic_file.h) are listed, so a checker can report them.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace windfx {

struct SequenceFrame {
    std::optional<std::int64_t> frame;  // none for a name without digits
    std::filesystem::path path;
};

struct CacheSequence {
    std::filesystem::path folder;
    std::string prefix, suffix;         // the file name around its frame digits; all in prefix when unnumbered
    int padding = 0;                    // digits of the shortest frame number, 0 when unnumbered
    std::vector<SequenceFrame> frames;  // ascending by frame, then by name; a frame may appear twice
                                        // (smoke.1.vdb and smoke.0001.vdb)

    bool numbered() const { return padding > 0; }
    /// folder/prefix####suffix, or the one file of an unnumbered sequence.
    std::filesystem::path pattern() const;
    /// The path frame `frame` of this sequence has (or would have).
    std::filesystem::path framePath(std::int64_t frame) const;
};

struct StaleTemporary {
    std::filesystem::path path;         // folder/.NAME.tmp-PID
    std::string finalName;              // NAME, the frame it was going to become
    std::int64_t pid = 0;               // the writer's process id
    std::optional<std::int64_t> frame;  // NAME's frame number
};

struct CacheFolder {
    std::vector<CacheSequence> sequences;  // sorted by pattern
    std::vector<StaleTemporary> temporaries;
};

/// The frame number and pattern of a file name; nullopt frame when it has no digits.
struct FrameName {
    std::optional<std::int64_t> frame;
    std::string prefix, suffix;  // around the digit run (the whole name in prefix when none)
    int digits = 0;
};
FrameName parseFrameName(const std::string& fileName);

/// The .vdb files directly inside `folder` (not its subfolders) grouped into sequences, and the
/// stale temporaries. Throws InputError when `folder` is not a readable folder.
CacheFolder scanCacheFolder(const std::filesystem::path& folder);

/// A one-frame sequence for a single .vdb file.
CacheSequence sequenceOfFile(const std::filesystem::path& file);

}  // namespace windfx
