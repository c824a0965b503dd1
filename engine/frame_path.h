#pragma once
// Output file patterns: the run of '#' in a pattern becomes the zero-padded frame number,
// "cache/smoke.####.vdb" → "cache/smoke.0001.vdb". A pattern must hold exactly one run.
#include <cstdint>
#include <string>

namespace windfx {

/// Throws InputError when the pattern has no run of '#', or more than one.
void checkFramePattern(const std::string& pattern);

std::string expandFramePattern(const std::string& pattern, std::int64_t frame);

}  // namespace windfx
