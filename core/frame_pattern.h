#pragma once
// Files of a sequence named by a pattern whose run of '#' is the frame number, zero-padded to the
// run's length: "walker.####.vdb" names "walker.0012.vdb" for frame 12 (and "walker.12345.vdb"
// for 12345). engine/cache/frame_path.h writes caches the same way; this is the reading side, for
// inputs (level-set obstacle sequences) in folders that cannot see engine/.
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace windfx {

/// The runs of '#' in a file name: where the first begins, how long it is, how many there are.
struct FrameRun {
    std::size_t begin = std::string::npos, length = 0;
    int count = 0;
};
FrameRun findFrameRun(std::string_view name);

/// Whether the pattern's file name (its last path component) holds a '#'.
bool isFramePattern(const std::string& pattern);

/// The pattern with its file name's run replaced by `frame`, zero-padded to the run's length.
std::string frameFile(const std::string& pattern, std::int64_t frame);

/// The frames (≥ 0) whose files are in the pattern's folder, named exactly as frameFile names them,
/// in increasing order; empty when there are none or the folder cannot be listed.
std::vector<std::int64_t> framesOnDisk(const std::string& pattern);

}  // namespace windfx
