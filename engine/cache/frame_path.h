#pragma once
// Output file patterns: the run of '#' in a pattern becomes the zero-padded frame number,
// "cache/smoke.####.vdb" → "cache/smoke.0001.vdb". A pattern must hold exactly one run.
#include <cstdint>
#include <string>
#include <string_view>

namespace windfx {

/// Throws InputError when the pattern has no run of '#', or more than one.
void checkFramePattern(const std::string& pattern);

std::string expandFramePattern(const std::string& pattern, std::int64_t frame);

/// Whether `name` is a file name the pattern's file name part can expand to (any frame number
/// of at least the run's width), e.g. "smoke.0012.vdb" for "cache/smoke.####.vdb"; for a pattern
/// whose run names a folder, the file name itself ("smoke.vdb" for "shot/####/smoke.vdb").
bool matchesFramePattern(const std::string& pattern, std::string_view name);

/// The pattern of a frame's extra output, named after the points' pattern so the files sort
/// together: the file name's part before the '#' run loses one trailing '.' or '_' separator and
/// gains "_" + suffix, then the separator and the run follow as before:
///   cache/smoke.####.vdb → cache/smoke_density.####.vdb,  smoke####.vdb → smoke_density####.vdb.
/// When the run is in a folder (shot/####/smoke.vdb) the suffix goes before the file's extension:
/// shot/####/smoke_density.vdb. Throws InputError unless the pattern has exactly one '#' run.
std::string derivedFramePattern(const std::string& pattern, std::string_view suffix);

/// The pattern of one part of a run split into shards (`windfx run --shard R/N`): ".part-R-of-N"
/// before the file name's extension, "cache/smoke.####.vdb" → "cache/smoke.####.part-0-of-3.vdb".
std::string partFramePattern(const std::string& pattern, std::uint32_t rank, std::uint32_t count);

}  // namespace windfx
