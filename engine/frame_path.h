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
/// of at least the run's width), e.g. "smoke.0012.vdb" for "cache/smoke.####.vdb".
bool matchesFramePattern(const std::string& pattern, std::string_view name);

}  // namespace windfx
