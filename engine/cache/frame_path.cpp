#include "engine/cache/frame_path.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "core/errors.h"
#include "core/frame_pattern.h"

namespace windfx {

void checkFramePattern(const std::string& pattern)
{
    const FrameRun run = findFrameRun(pattern);
    if (run.count != 1) {
        throw InputError("--out " + pattern + ": the pattern needs exactly one run of '#' for the frame number, e.g. " +
                         "cache/smoke.####.vdb");
    }
    if (pattern.size() < 4 || pattern.substr(pattern.size() - 4) != ".vdb") {
        throw InputError("--out " + pattern + ": the pattern must end in .vdb");
    }
}

std::string expandFramePattern(const std::string& pattern, std::int64_t frame)
{
    const FrameRun run = findFrameRun(pattern);
    char digits[32];
    std::snprintf(digits, sizeof digits, "%0*lld", static_cast<int>(run.length), static_cast<long long>(frame));
    return pattern.substr(0, run.begin) + digits + pattern.substr(run.begin + run.length);
}

bool matchesFramePattern(const std::string& pattern, std::string_view name)
{
    const std::string file = std::filesystem::path(pattern).filename().string();
    const FrameRun run = findFrameRun(file);
    if (run.count == 0) return name == file;  // the frame number names a folder: shot/####/smoke.vdb
    if (run.count != 1) return false;
    const std::string_view prefix = std::string_view(file).substr(0, run.begin);
    const std::string_view suffix = std::string_view(file).substr(run.begin + run.length);
    if (name.size() < prefix.size() + run.length + suffix.size() || !name.starts_with(prefix) ||
        !name.ends_with(suffix))
        return false;
    const std::string_view digits = name.substr(prefix.size(), name.size() - prefix.size() - suffix.size());
    return std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; });
}

std::string derivedFramePattern(const std::string& pattern, std::string_view suffix)
{
    const FrameRun run = findFrameRun(pattern);
    if (run.count != 1) {
        throw InputError(pattern + ": a frame pattern needs exactly one run of '#' for the frame number");
    }
    const std::size_t slash = pattern.rfind('/');
    const std::size_t nameBegin = slash == std::string::npos ? 0 : slash + 1;
    std::string out;
    if (run.begin < nameBegin) {  // the run names a folder: tag the file name before its extension
        const std::size_t dot = pattern.rfind('.');
        const std::size_t at = dot == std::string::npos || dot <= nameBegin ? pattern.size() : dot;
        out.append(pattern, 0, at).append("_").append(suffix).append(pattern, at);
        return out;
    }
    std::size_t stemEnd = run.begin;
    if (stemEnd > nameBegin && (pattern[stemEnd - 1] == '.' || pattern[stemEnd - 1] == '_')) --stemEnd;
    out.append(pattern, 0, stemEnd);
    if (stemEnd == nameBegin) {  // "####.vdb": the suffix alone is the stem, "density_####.vdb"
        out.append(suffix).append(stemEnd == run.begin ? "_" : "");
    } else {
        out.append("_").append(suffix);
    }
    out.append(pattern, stemEnd, std::string::npos);  // the separator, the run and the rest
    return out;
}

std::string partFramePattern(const std::string& pattern, std::uint32_t rank, std::uint32_t count)
{
    const std::size_t slash = pattern.rfind('/');
    const std::size_t nameBegin = slash == std::string::npos ? 0 : slash + 1;
    const std::size_t dot = pattern.rfind('.');
    // No extension ("smoke.####" has none: its last dot leads the frame number): at the end.
    const bool extension = dot != std::string::npos && dot > nameBegin && pattern.find('#', dot) == std::string::npos;
    const std::size_t at = extension ? dot : pattern.size();
    return pattern.substr(0, at) + ".part-" + std::to_string(rank) + "-of-" + std::to_string(count) +
           pattern.substr(at);
}

}  // namespace windfx
