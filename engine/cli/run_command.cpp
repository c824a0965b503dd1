// windfx run: simulate a preset and write its frames as VDB point caches (engine/run/run_scene.h),
// with the progress line, the stop signals, the MPI ranks' merge and the summary.

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <optional>
#include <tuple>

#include "core/errors.h"
#include "engine/cache/frame_path.h"
#include "engine/cli/commands.h"
#include "engine/cli/json_writer.h"
#include "engine/cli/mpi_ranks.h"
#include "engine/cli/process_heap.h"
#include "engine/cli/progress.h"
#include "engine/run/run_scene.h"
#include "engine/run/stop_signals.h"

namespace windfx::cli {

namespace {

std::int64_t parseFrameNumber(std::string_view text, const std::string& whole)
{
    std::int64_t v = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
    if (text.empty() || ec != std::errc() || end != text.data() + text.size()) {
        throw InputError("--frames " + whole + ": expected A-B or A, with whole frame numbers >= 1");
    }
    return v;
}

}  // namespace

std::pair<std::int64_t, std::int64_t> parseFrameRange(const std::string& text)
{
    const std::size_t dash = text.find('-');
    std::int64_t a, b;
    if (dash == std::string::npos) {
        a = b = parseFrameNumber(text, text);
    } else {
        a = parseFrameNumber(std::string_view(text).substr(0, dash), text);
        b = parseFrameNumber(std::string_view(text).substr(dash + 1), text);
    }
    if (a < 1 || b < a || b > 1000000) {
        throw InputError("--frames " + text + ": expected A-B with 1 <= A <= B <= 1000000");
    }
    return {a, b};
}

namespace {

// "R/N" of --shard: shard R of N, 0 <= R < N.
Shard parseShard(const std::string& text)
{
    if (text.empty()) return {};
    const char *begin = text.data(), *end = begin + text.size();
    std::uint32_t r = 0, n = 0;
    const auto [slash, rankError] = std::from_chars(begin, end, r);
    bool ok = rankError == std::errc() && slash != end && *slash == '/';
    if (ok) {
        const auto [last, countError] = std::from_chars(slash + 1, end, n);
        ok = countError == std::errc() && last == end && n >= 1 && n <= 4096 && r < n;
    }
    if (!ok) throw InputError("--shard " + text + ": expected R/N with 0 <= R < N <= 4096, e.g. 0/4");
    return {r, n};
}

// What `windfx run --json` prints at the end of a run (or of a resume with nothing left to do).
void printRunSummary(const RunResult& r, const std::string& preset, Shard shard)
{
    JsonWriter j;
    j.beginObject();
    j.key("preset").value(preset);
    if (shard.count > 1) {
        j.key("shard").beginObject();
        j.key("rank").value(static_cast<std::int64_t>(shard.rank));
        j.key("count").value(static_cast<std::int64_t>(shard.count));
        j.endObject();
    }
    j.key("frames").beginObject();
    j.key("first").value(r.firstFrame).key("last").value(r.lastFrame);
    j.key("written").value(r.written);
    if (r.resumedAfter >= 0) j.key("resumed_after").value(r.resumedAfter);
    j.endObject();
    j.key("particles").beginObject();
    j.key("live").value(static_cast<std::uint64_t>(r.live));
    j.key("born").value(r.born);
    const DeathCounts& d = r.deaths;
    j.key("died").beginObject();
    j.key("age").value(d.age).key("outside").value(d.outside).key("collision").value(d.collision);
    j.key("non_finite").value(d.nonFinite).key("dropped_at_cap").value(d.dropped);
    j.endObject().endObject();
    // This process's own (a shard's share in a sharded or MPI run, as the particles are).
    j.key("collisions").value(r.collisions);
    j.key("obstacles").beginArray();
    for (std::size_t k = 0; k < r.obstacles.size(); ++k) {
        const RunResult::ObstacleHits& o = r.obstacles[k];
        j.beginObject();
        j.key("index").value(static_cast<std::int64_t>(k)).key("shape").value(o.shape);
        j.key("moving").value(o.moving).key("hits").value(o.hits);
        j.endObject();
    }
    j.endArray();
    j.key("steps").beginObject();
    j.key("total").value(r.steps);
    for (std::size_t k = 0; k < r.kinds.size(); ++k)
        j.key(std::string(particleKindName(r.kinds[k])) + "_last_frame")
            .value(static_cast<std::int64_t>(r.lastFrameStats.steps[k]));
    j.endObject();
    j.key("threads").value(static_cast<std::int64_t>(r.threads));
    j.key("seconds").beginObject();
    j.key("total")
        .value(r.seconds)
        .key("writer_busy")
        .value(r.writerBusy)
        .key("waited_for_writer")
        .value(r.waitedForWriter);
    j.endObject();
    j.key("files").beginArray();
    for (const std::string& f : r.files) j.value(f);
    j.endArray();
    j.endObject();
    std::printf("%s\n", j.str().c_str());
}

// Never silent: what the run met that the frames do not show.
void printWarnings(const RunResult& r)
{
    if (r.lastFrameStats.unconvergedSolves > 0) {
        // A solve that hit its cap moved its particle with the last iterate.
        std::fprintf(stderr,
                     "windfx: warning: %llu of %llu implicit velocity solves did not converge; raise "
                     "[dust] newton_iterations or newton_tolerance, or use smaller steps\n",
                     static_cast<unsigned long long>(r.lastFrameStats.unconvergedSolves),
                     static_cast<unsigned long long>(r.lastFrameStats.solves));
    }
    if (r.deaths.dropped > 0) {
        std::fprintf(stderr,
                     "windfx: warning: the particle cap [scene] max_particles = %llu was reached: %llu birth(s) "
                     "dropped\n",
                     static_cast<unsigned long long>(r.maxParticles),
                     static_cast<unsigned long long>(r.deaths.dropped));
    }
    if (r.deaths.nonFinite > 0) {
        std::fprintf(stderr, "windfx: warning: %llu particle(s) became non-finite and were removed, never written\n",
                     static_cast<unsigned long long>(r.deaths.nonFinite));
    }
}

// Under mpirun, once every rank's parts are on disk: the ranks merge the frames side by side,
// frame f by rank f mod N, each exactly as `windfx merge` does, and the summary names the merged
// files.
void mergeAsRanks(const MpiRanks& ranks, const RunOptions& options, RunResult& result)
{
    if (!ranks.allSucceeded(true)) throw RuntimeError("another rank failed; its error is above");
    if (options.mpiFrames != "merged") return;
    mergeFramesOfRank(result.pattern, result.firstFrame, result.lastFrame, ranks.rank(), ranks.size());
    if (!ranks.allSucceeded(true)) throw RuntimeError("another rank failed to merge; its error is above");
    result.files.clear();
    for (std::int64_t f = result.firstFrame; f <= result.lastFrame; ++f) {
        result.files.push_back(expandFramePattern(result.pattern, f));
        if (options.density)
            result.files.push_back(expandFramePattern(derivedFramePattern(result.pattern, "density"), f));
        if (options.wind) result.files.push_back(expandFramePattern(derivedFramePattern(result.pattern, "wind"), f));
    }
    if (!options.quiet)
        std::fprintf(stderr, "windfx: %u ranks merged their parts into %lld frame(s)\n", ranks.size(),
                     static_cast<long long>(result.lastFrame - result.firstFrame + 1));
}

}  // namespace

int runCommand(const RunOptions& given)
{
    // --low-memory trades time for memory: the writer's page buffers are mapped and unmapped by
    // glibc, not kept in the heap, 2 bytes a particle less at the peak (docs/PERFORMANCE.md).
    if (!given.lowMemory) keepLargeBlocksInTheHeap();
    RunOptions options = given;
    const MpiRanks& ranks = mpiRanks();
    if (ranks.active() && ranks.rank() != 0) options.quiet = true, options.json = false;  // rank 0 speaks for the job
    // Everything the user gave is validated before the first file is touched.
    RunSettings settings;
    SceneDef& scene = settings.scene;
    scene = loadScene(options.preset, options.sets);
    if (options.seed) {
        if (*options.seed < 0) throw InputError("--seed " + std::to_string(*options.seed) + ": expected a seed >= 0");
        scene.simulation.seed = static_cast<std::uint64_t>(*options.seed);
    }
    if (options.particleScale) {
        if (!(*options.particleScale > 0.0 && *options.particleScale <= 1000.0))
            throw InputError("--particle-scale " + std::to_string(*options.particleScale) +
                             ": expected a number in (0, 1000]");
        scaleParticleCount(scene, *options.particleScale);
    }
    if (!options.up.empty()) {
        if (options.up != "y" && options.up != "z") throw InputError("--up " + options.up + ": expected y or z");
        scene.cache.upAxis = options.up == "y" ? UpAxis::Y : UpAxis::Z;
    }
    if (!options.frames.empty()) std::tie(scene.firstFrame, scene.lastFrame) = parseFrameRange(options.frames);
    // Under mpirun each rank is its shard.
    if (launchedAsRanks() && !ranks.active())
        throw InputError(
            "started as MPI ranks, but this windfx was built without MPI (CMake WINDFX_MPI); run the "
            "shards as separate processes with --shard R/N instead");
    if (ranks.active() && !options.shard.empty())
        throw InputError("--shard " + options.shard + ": under mpirun each rank is its own shard; leave --shard out");
    if (options.mpiFrames != "merged" && options.mpiFrames != "parts")
        throw InputError("--mpi-frames " + options.mpiFrames + ": expected merged or parts");
    settings.shard = ranks.active() ? Shard{ranks.rank(), ranks.size()} : parseShard(options.shard);
    settings.pattern = options.out;
    settings.threads = options.threads;
    settings.density = options.density, settings.wind = options.wind;
    settings.resume = options.resume, settings.lowMemory = options.lowMemory;
    if (ranks.active() && options.mpiFrames == "merged" && options.resume)
        settings.mergedPattern = options.out.empty() ? "cache/" + scene.name + ".####.vdb" : options.out;
    const std::string presetName = scene.name;
    const Shard shard = settings.shard;

    const StopSignals stopSignals;
    std::optional<Progress> progress;
    RunObserver observer;
    observer.started = [&](std::int64_t frames) { progress.emplace(frames, options.quiet); };
    observer.note = [&](const std::string& text) {
        if (!options.quiet) std::fprintf(stderr, "windfx: %s\n", text.c_str());
    };
    observer.frameDone = [&](const FrameDone& f) { progress->frame(f.done, f.frame, f.particles, f.steps); };
    observer.stopRequested = [&] { return stopSignals.received() != 0; };
    RunResult result = runScene(std::move(settings), observer);
    if (progress) progress->finish();
    if (result.alreadyComplete && !ranks.active()) {
        if (options.json) printRunSummary(result, presetName, shard);
        return 0;
    }
    // A signal after the last frame stopped nothing: the run is complete.
    if (const int signal = stopSignals.received(); signal != 0 && result.stopped) {
        throw Interrupted("stopped by " + std::string(stopSignalName(signal)) + " after frame " +
                              std::to_string(result.frame) +
                              ": the frames written are complete; run the same command with --resume to continue",
                          128 + signal);
    }
    printWarnings(result);
    if (ranks.active()) mergeAsRanks(ranks, options, result);
    if (options.json) printRunSummary(result, presetName, shard);
    if (!options.quiet) {
        std::fprintf(stderr,
                     "windfx: wrote %lld frame(s) %s .. %s (%zu particles in the last) in %.2f s on %d thread(s), "
                     "%llu steps\n",
                     static_cast<long long>(result.written),
                     expandFramePattern(result.pattern, std::max(result.firstFrame, result.resumedAfter + 1)).c_str(),
                     expandFramePattern(result.pattern, result.lastFrame).c_str(), result.live, result.seconds,
                     result.threads, static_cast<unsigned long long>(result.steps));
    }
    return 0;
}

}  // namespace windfx::cli
