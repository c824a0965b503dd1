// windfx merge: joins the part files of a run split into shards (`windfx run --shard R/N`) into the
// whole run's frames, frame by frame (engine/cache/shard_parts.h).
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "core/errors.h"
#include "engine/cache/frame_path.h"
#include "engine/cache/shard_parts.h"
#include "engine/cli/commands.h"
#include "engine/cli/json_writer.h"
#include "engine/cli/process_heap.h"

namespace windfx::cli {

int mergeCommand(const MergeOptions& options)
{
    keepLargeBlocksInTheHeap();
    checkFramePattern(options.pattern);
    std::vector<std::int64_t> frames;
    if (options.frames.empty()) {
        frames = framesWithParts(options.pattern);
        if (frames.empty()) {
            throw InputError(options.pattern + ": no part files (" +
                             partFramePattern(options.pattern, 0, 1)
                                 .replace(partFramePattern(options.pattern, 0, 1).rfind("-0-of-1"), 7, "-R-of-N") +
                             ") to merge");
        }
    } else {
        const auto [a, b] = parseFrameRange(options.frames);
        for (std::int64_t f = a; f <= b; ++f) frames.push_back(f);
    }
    std::vector<MergedFrame> merged;
    std::vector<double> seconds;
    std::uint64_t removed = 0;
    for (std::int64_t f : frames) {
        const auto start = std::chrono::steady_clock::now();
        merged.push_back(mergeFrame(options.pattern, f));
        seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
        // Only once the whole frame is in place.
        if (options.removeParts) {
            for (const std::filesystem::path& part : merged.back().partFiles) {
                std::error_code ec;
                if (std::filesystem::remove(part, ec)) ++removed;
            }
        }
        if (!options.quiet && !options.json) {
            std::fprintf(stderr, "windfx: frame %lld: %u parts, %llu points -> %s\n", static_cast<long long>(f),
                         merged.back().parts, static_cast<unsigned long long>(merged.back().points),
                         merged.back().written.front().string().c_str());
        }
    }
    if (options.json) {
        JsonWriter j;
        j.beginObject();
        j.key("frames").beginArray();
        for (std::size_t i = 0; i < merged.size(); ++i) {
            const MergedFrame& m = merged[i];
            j.beginObject();
            j.key("frame").value(m.frame).key("parts").value(static_cast<std::int64_t>(m.parts));
            j.key("points").value(m.points).key("seconds").value(seconds[i]);
            j.key("files").beginArray();
            for (const std::filesystem::path& p : m.written) j.value(p.string());
            j.endArray();
            j.endObject();
        }
        j.endArray();
        j.key("parts_removed").value(removed);
        j.endObject();
        std::printf("%s\n", j.str().c_str());
    }
    return 0;
}

}  // namespace windfx::cli
