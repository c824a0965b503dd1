#include "core/frame_pattern.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <system_error>

namespace windfx {

namespace {

std::size_t nameBegin(const std::string& pattern)
{
    const std::size_t slash = pattern.find_last_of('/');
    return slash == std::string::npos ? 0 : slash + 1;
}

}  // namespace

FrameRun findFrameRun(std::string_view name)
{
    FrameRun run;
    for (std::size_t i = 0; i < name.size();) {
        if (name[i] != '#') {
            ++i;
            continue;
        }
        std::size_t j = i;
        while (j < name.size() && name[j] == '#') ++j;
        if (run.count == 0) run.begin = i, run.length = j - i;
        ++run.count;
        i = j;
    }
    return run;
}

bool isFramePattern(const std::string& pattern) { return pattern.find('#', nameBegin(pattern)) != std::string::npos; }

std::string frameFile(const std::string& pattern, std::int64_t frame)
{
    const std::size_t at = nameBegin(pattern);
    const FrameRun run = findFrameRun(std::string_view(pattern).substr(at));
    if (run.count == 0) return pattern;
    char digits[32];
    std::snprintf(digits, sizeof digits, "%0*lld", static_cast<int>(run.length), static_cast<long long>(frame));
    return pattern.substr(0, at + run.begin) + digits + pattern.substr(at + run.begin + run.length);
}

std::vector<std::int64_t> framesOnDisk(const std::string& pattern)
{
    const std::size_t at = nameBegin(pattern);
    const std::string name = pattern.substr(at);
    const FrameRun run = findFrameRun(name);
    std::vector<std::int64_t> frames;
    if (run.count != 1) return frames;
    const std::string prefix = name.substr(0, run.begin), suffix = name.substr(run.begin + run.length);
    const std::filesystem::path folder =
        at == 0 ? std::filesystem::path(".") : std::filesystem::path(pattern.substr(0, at));
    std::error_code ec;
    for (std::filesystem::directory_iterator it(folder, ec), end; !ec && it != end; it.increment(ec)) {
        const std::string file = it->path().filename().string();
        if (file.size() <= prefix.size() + suffix.size() || !file.starts_with(prefix) || !file.ends_with(suffix))
            continue;
        const std::string digits = file.substr(prefix.size(), file.size() - prefix.size() - suffix.size());
        if (digits.size() > 18 ||
            !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }))
            continue;
        const std::int64_t frame = std::stoll(digits);
        // "walker.01.vdb" is not frame 1 of "walker.####.vdb": only the name frameFile gives.
        if (frameFile(name, frame) != file) continue;
        frames.push_back(frame);
    }
    std::sort(frames.begin(), frames.end());
    return frames;
}

}  // namespace windfx
