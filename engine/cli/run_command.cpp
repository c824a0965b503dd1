// windfx run: simulate a preset and write its frames as VDB point caches.
#include <tbb/global_control.h>
#include <tbb/info.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <memory>
#include <optional>
#include <set>

#include "core/atomic_file.h"
#include "core/digest.h"
#include "core/errors.h"
#include "core/version.h"
#include "engine/cache/frame_path.h"
#include "engine/cache/frame_writer.h"
#include "engine/cache/shard_parts.h"
#include "engine/cache/state_file.h"
#include "engine/cli/commands.h"
#include "engine/cli/json_writer.h"
#include "engine/cli/mpi_ranks.h"
#include "engine/cli/progress.h"
#include "engine/run/background_writer.h"
#include "engine/run/frame_outputs.h"
#include "engine/run/stop_signals.h"
#include "engine/sim/simulation.h"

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

// What makes a run's frames what they are: the preset text (wherever it now lives), the engine and
// every option that changes a frame. A resumed run must match it.
std::uint64_t runFingerprint(const SceneDef& scene, const FrameOutputs& outputs)
{
    Digest d;
    d.add(kEngineVersion).add("\n");
    for (const std::string& pattern : outputs.framePatterns()) d.add(pattern).add("\n");
    d.addValue(scene.presetDigest).addValue(scene.simulation.seed).addValue(scene.particleScale);
    d.addValue(static_cast<int>(scene.cache.upAxis));
    return d.value();
}

// Hidden temporaries of this pattern's files left by a killed run: never frames, only clutter.
void removeStaleTemporaries(const FrameOutputs& outputs, std::int64_t first, std::int64_t last)
{
    const std::vector<std::string> patterns = outputs.framePatterns();
    std::set<std::filesystem::path> folders{outputs.state.parent_path()};
    for (const std::string& pattern : patterns)
        for (std::int64_t f = first; f <= last && folders.size() < 100000; ++f)
            folders.insert(std::filesystem::path(expandFramePattern(pattern, f)).parent_path());
    const std::string stateName = outputs.state.filename().string();
    for (const std::filesystem::path& folder : folders) {
        std::error_code ec;
        for (const auto& entry : std::filesystem::directory_iterator(folder.empty() ? "." : folder, ec)) {
            const std::string name = entry.path().filename().string();
            if (!isTemporaryName(name)) continue;
            const std::string original = name.substr(1, name.rfind(".tmp-") - 1);
            const bool ours = std::any_of(patterns.begin(), patterns.end(), [&](const std::string& pattern) {
                return matchesFramePattern(pattern, original);
            });
            if (ours || original == stateName) {
                std::error_code ignored;
                std::filesystem::remove(entry.path(), ignored);
            }
        }
    }
}

// The frame a run continues from: the saved state, after checking that the frames asked for
// begin within the saved run's frames and that every frame it claims is on disk. nullopt when
// there is nothing to resume (a first attempt): the run starts afresh.
std::optional<SavedRun> stateToResume(const FrameOutputs& outputs, std::int64_t firstFrame,
                                      const std::string& mergedPattern = "")
{
    std::error_code ec;
    if (!std::filesystem::exists(outputs.state, ec)) return std::nullopt;
    SavedRun saved = readStateFile(outputs.state, outputs.fingerprint);
    const SimulationState& state = saved.state;
    if (firstFrame < saved.firstFrame || firstFrame > state.frame + 1) {
        // Frames outside the saved run's were never written by it (or would leave a gap).
        throw InputError("--frames: the resume state " + outputs.state.string() + " continues frames " +
                         std::to_string(saved.firstFrame) + "-" + std::to_string(state.frame) +
                         "; resume with a first frame in " + std::to_string(saved.firstFrame) + "-" +
                         std::to_string(state.frame + 1) + ", or run without --resume to start again");
    }
    for (const std::string& pattern : outputs.framePatterns()) {
        for (std::int64_t f = saved.firstFrame; f <= state.frame; ++f) {
            const std::string frame = expandFramePattern(pattern, f);
            // A shard's part may already be merged into the whole frame (mpirun, merged frames).
            const bool merged = pattern == outputs.points && !mergedPattern.empty() &&
                                std::filesystem::is_regular_file(expandFramePattern(mergedPattern, f), ec);
            if (!merged && !std::filesystem::is_regular_file(frame, ec)) {
                throw InputError(frame + ": missing, although the resume state " + outputs.state.string() +
                                 " is at frame " + std::to_string(state.frame) +
                                 "; run without --resume to start again");
            }
        }
    }
    return saved;
}

FrameMetadata frameMetadata(std::int64_t frame, double time, const SceneDef& scene, const std::string& preset,
                            const std::string& steps, Shard shard, bool density)
{
    FrameMetadata meta;
    meta.frame = frame, meta.time = time, meta.fps = scene.simulation.fps, meta.seed = scene.simulation.seed;
    meta.preset = preset, meta.substeps = steps;
    if (shard.count > 1) {
        std::vector<std::string> emitters;
        for (const EmitterEntry& e : scene.simulation.emitters) emitters.push_back(e.def.name);
        meta.extra = partMetadata(shard, scene.cache, emitters, density);
    }
    return meta;
}

// What `windfx run --json` prints at the end of a run (or of a resume with nothing left to do).
struct RunSummary {
    std::string preset;
    std::int64_t firstFrame = 0, lastFrame = 0;
    std::int64_t resumedAfter = -1;  // the frame a resume continued from; -1 = not resumed
    std::int64_t written = 0;        // frames written by this run
    std::vector<std::string> files;  // every frame file written, in order
    std::uint64_t steps = 0;
    int threads = 0;
    double seconds = 0.0, writerBusy = 0.0, waitedForWriter = 0.0;
};

void printRunSummary(const RunSummary& r, const Simulation& simulation)
{
    JsonWriter j;
    j.beginObject();
    j.key("preset").value(r.preset);
    if (simulation.shard().count > 1) {
        j.key("shard").beginObject();
        j.key("rank").value(static_cast<std::int64_t>(simulation.shard().rank));
        j.key("count").value(static_cast<std::int64_t>(simulation.shard().count));
        j.endObject();
    }
    j.key("frames").beginObject();
    j.key("first").value(r.firstFrame).key("last").value(r.lastFrame);
    j.key("written").value(r.written);
    if (r.resumedAfter >= 0) j.key("resumed_after").value(r.resumedAfter);
    j.endObject();
    j.key("particles").beginObject();
    j.key("live").value(static_cast<std::uint64_t>(simulation.particleCount()));
    j.key("born").value(simulation.totalBorn());
    const DeathCounts& d = simulation.deaths();
    j.key("died").beginObject();
    j.key("age").value(d.age).key("outside").value(d.outside).key("collision").value(d.collision);
    j.key("non_finite").value(d.nonFinite).key("dropped_at_cap").value(d.dropped);
    j.endObject().endObject();
    j.key("steps").beginObject();
    j.key("total").value(r.steps);
    const FrameStats stats = simulation.lastFrameStats();
    for (std::size_t k = 0; k < simulation.kinds().size(); ++k)
        j.key(std::string(particleKindName(simulation.kinds()[k])) + "_last_frame")
            .value(static_cast<std::int64_t>(stats.steps[k]));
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

}  // namespace

int runCommand(const RunOptions& given)
{
    RunOptions options = given;
    const MpiRanks& ranks = mpiRanks();
    if (ranks.active() && ranks.rank() != 0) options.quiet = true, options.json = false;  // rank 0 speaks for the job
    // Everything the user gave is validated before the first file is touched.
    SceneDef scene = loadScene(options.preset, options.sets);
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
    if (options.threads < 0)
        throw InputError("--threads " + std::to_string(options.threads) + ": expected N >= 1 (or 0 for all cores)");
    // Under mpirun each rank is its shard.
    if (launchedAsRanks() && !ranks.active())
        throw InputError(
            "started as MPI ranks, but this windfx was built without MPI (CMake WINDFX_MPI); run the "
            "shards as separate processes with --shard R/N instead");
    if (ranks.active() && !options.shard.empty())
        throw InputError("--shard " + options.shard + ": under mpirun each rank is its own shard; leave --shard out");
    if (options.mpiFrames != "merged" && options.mpiFrames != "parts")
        throw InputError("--mpi-frames " + options.mpiFrames + ": expected merged or parts");
    const Shard shard = ranks.active() ? Shard{ranks.rank(), ranks.size()} : parseShard(options.shard);
    if (shard.count > scene.simulation.timeStep.cohorts) {
        throw InputError("--shard " + options.shard +
                         ": the preset's [time_step] cohorts = " + std::to_string(scene.simulation.timeStep.cohorts) +
                         " splits a run into at most " + std::to_string(scene.simulation.timeStep.cohorts) + " shards");
    }
    const std::string pattern = options.out.empty() ? "cache/" + scene.name + ".####.vdb" : options.out;
    checkFramePattern(pattern);
    checkOutputDirectory(std::filesystem::path(expandFramePattern(pattern, scene.firstFrame)).parent_path());
    FrameOutputs outputs;
    // A shard writes its part of the points, lossless, for `windfx merge` (shard_parts.h), which
    // also writes the density from the merged points; the wind is the same in every shard, so
    // shard 0 alone writes it, as the whole run would.
    const std::string part = shard.count > 1 ? partFramePattern(pattern, shard.rank, shard.count) : pattern;
    outputs.points = part;
    if (shard.count > 1) outputs.pointOptions = partCacheOptions(scene.cache);
    if (options.density && shard.count <= 1) outputs.density = derivedFramePattern(pattern, "density");
    if (options.wind && shard.rank == 0) outputs.wind = derivedFramePattern(pattern, "wind");
    outputs.state = stateFilePath(part);
    outputs.fingerprint = runFingerprint(scene, outputs);
    outputs.firstFrame = scene.firstFrame;
    std::optional<SavedRun> resumeFrom;
    if (options.resume)
        resumeFrom = stateToResume(outputs, scene.firstFrame,
                                   ranks.active() && options.mpiFrames == "merged" ? pattern : std::string());
    if (resumeFrom) outputs.firstFrame = resumeFrom->firstFrame;  // the state keeps naming all its frames

    const int threads = options.threads > 0 ? options.threads : tbb::info::default_concurrency();
    tbb::global_control threadLimit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
    reportFileSizeLimitAsError();
    const StopSignals stopSignals;

    const auto start = std::chrono::steady_clock::now();
    const std::string presetName = scene.name;
    RunSummary summary;
    summary.preset = presetName, summary.firstFrame = scene.firstFrame, summary.lastFrame = scene.lastFrame;
    summary.threads = threads;
    const SceneDef s = scene;
    Simulation simulation(std::move(scene.simulation), shard);
    removeStaleTemporaries(outputs, s.firstFrame, s.lastFrame);
    if (resumeFrom) {
        // Under mpirun the ranks still merge what is left to merge.
        if (resumeFrom->state.frame >= s.lastFrame && !ranks.active()) {
            if (!options.quiet)
                std::fprintf(stderr, "windfx: nothing to resume: frames %s .. %s are complete\n",
                             expandFramePattern(pattern, resumeFrom->firstFrame).c_str(),
                             expandFramePattern(pattern, resumeFrom->state.frame).c_str());
            summary.resumedAfter = resumeFrom->state.frame;
            if (options.json) printRunSummary(summary, simulation);
            return 0;
        }
        summary.resumedAfter = resumeFrom->state.frame;
        simulation.restoreState(std::move(resumeFrom->state));
        if (!options.quiet)
            std::fprintf(stderr, "windfx: resuming after frame %lld (%zu particles)\n",
                         static_cast<long long>(simulation.frame()), simulation.particleCount());
    } else {
        std::error_code ignored;
        std::filesystem::remove(outputs.state, ignored);  // a fresh run never continues an older one
        if (options.resume && !options.quiet)
            std::fprintf(stderr, "windfx: nothing to resume in %s: starting at the beginning\n",
                         outputs.state.parent_path().string().c_str());
    }
    const std::int64_t resumedAt = simulation.frame();

    Progress progress(s.lastFrame - resumedAt, options.quiet);
    for (ParticleKind kind : simulation.kinds()) outputs.groups.setNames.emplace_back(particleKindName(kind));
    for (const EmitterEntry& e : s.simulation.emitters) outputs.groups.emitterNames.push_back(e.def.name);
    std::int64_t written = 0;
    std::uint64_t totalSteps = 0;
    BackgroundWriter writer;
    // A write error surfaces at the next frame (or the end) and stops the run; the frames before
    // it, and the resume state that names them, are whole.
    auto waitForWriter = [&] {
        try {
            writer.wait();
        } catch (const RuntimeError& e) {
            throw RuntimeError(std::string(e.what()) +
                               "; the frames before it are complete, fix the cause and run "
                               "again with --resume");
        }
    };
    while (simulation.frame() < s.lastFrame && stopSignals.received() == 0) {
        simulation.advanceFrame();
        const std::int64_t f = simulation.frame();
        const std::string steps = simulation.describeSteps();
        for (int k : simulation.lastFrameStats().steps) totalSteps += static_cast<std::uint64_t>(k);
        if (f >= s.firstFrame && options.lowMemory) {
            // No copy: the frame is written from the particles themselves, which go back after.
            SimulationState state = simulation.lendState();
            const FrameMetadata meta = frameMetadata(f, state.time, s, presetName, steps, shard, options.density);
            writer.submit([&state, meta, &outputs, &s] { writeFrameOutputs(outputs, state, meta, s); });
            std::exception_ptr failed;
            try {
                waitForWriter();
            } catch (...) {
                failed = std::current_exception();
            }
            simulation.takeBackState(std::move(state));
            if (failed) std::rethrow_exception(failed);
            ++written;
            for (const std::string& p : outputs.framePatterns()) summary.files.push_back(expandFramePattern(p, f));
        } else if (f >= s.firstFrame) {
            waitForWriter();  // at most one frame in flight: its copy is the only extra memory
            auto state = std::make_shared<SimulationState>(simulation.captureState());
            const FrameMetadata meta = frameMetadata(f, state->time, s, presetName, steps, shard, options.density);
            writer.submit([state, meta, &outputs, &s] { writeFrameOutputs(outputs, std::move(*state), meta, s); });
            ++written;
            for (const std::string& p : outputs.framePatterns()) summary.files.push_back(expandFramePattern(p, f));
        }
        progress.frame(f - resumedAt, f, simulation.particleCount(), steps);
    }
    waitForWriter();
    writer.finish();
    progress.finish();
    // A signal after the last frame stopped nothing: the run is complete.
    if (const int signal = stopSignals.received(); signal != 0 && simulation.frame() < s.lastFrame) {
        throw Interrupted("stopped by " + std::string(stopSignalName(signal)) + " after frame " +
                              std::to_string(simulation.frame()) +
                              ": the frames written are complete; run the same command with --resume to continue",
                          128 + signal);
    }
    const FrameStats stats = simulation.lastFrameStats();
    if (stats.unconvergedSolves > 0) {
        // Never silent: a solve that hit its cap moved its particle with the last iterate.
        std::fprintf(stderr,
                     "windfx: warning: %llu of %llu implicit velocity solves did not converge; raise "
                     "[dust] newton_iterations or newton_tolerance, or use smaller steps\n",
                     static_cast<unsigned long long>(stats.unconvergedSolves),
                     static_cast<unsigned long long>(stats.solves));
    }
    if (simulation.deaths().dropped > 0) {
        std::fprintf(stderr,
                     "windfx: warning: the particle cap [scene] max_particles = %llu was reached: %llu birth(s) "
                     "dropped\n",
                     static_cast<unsigned long long>(s.simulation.maxParticles),
                     static_cast<unsigned long long>(simulation.deaths().dropped));
    }
    if (simulation.deaths().nonFinite > 0) {
        std::fprintf(stderr, "windfx: warning: %llu particle(s) became non-finite and were removed, never written\n",
                     static_cast<unsigned long long>(simulation.deaths().nonFinite));
    }
    if (ranks.active()) {
        // Every rank's parts are on disk once all ranks get here; then the ranks merge the frames
        // side by side, frame f by rank f mod N, each exactly as `windfx merge` does.
        if (!ranks.allSucceeded(true)) throw RuntimeError("another rank failed; its error is above");
        if (options.mpiFrames == "merged") {
            for (std::int64_t f = s.firstFrame; f <= s.lastFrame; ++f) {
                if (static_cast<std::uint64_t>(f - s.firstFrame) % ranks.size() != ranks.rank()) continue;
                std::error_code ec;
                if (!std::filesystem::exists(expandFramePattern(partFramePattern(pattern, 0, ranks.size()), f), ec) &&
                    std::filesystem::exists(expandFramePattern(pattern, f), ec))
                    continue;  // merged before a resume
                const MergedFrame m = mergeFrame(pattern, f);
                for (const std::filesystem::path& p : m.partFiles) std::filesystem::remove(p);
            }
            if (!ranks.allSucceeded(true)) throw RuntimeError("another rank failed to merge; its error is above");
            summary.files.clear();
            for (std::int64_t f = s.firstFrame; f <= s.lastFrame; ++f) {
                summary.files.push_back(expandFramePattern(pattern, f));
                if (options.density)
                    summary.files.push_back(expandFramePattern(derivedFramePattern(pattern, "density"), f));
                if (options.wind) summary.files.push_back(expandFramePattern(derivedFramePattern(pattern, "wind"), f));
            }
        }
        if (!options.quiet && options.mpiFrames == "merged")
            std::fprintf(stderr, "windfx: %u ranks merged their parts into %lld frame(s)\n", ranks.size(),
                         static_cast<long long>(s.lastFrame - s.firstFrame + 1));
    }
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (options.json) {
        summary.written = written, summary.steps = totalSteps, summary.seconds = seconds;
        summary.writerBusy = writer.busySeconds(), summary.waitedForWriter = writer.waitedSeconds();
        printRunSummary(summary, simulation);
    }
    if (!options.quiet) {
        std::fprintf(stderr,
                     "windfx: wrote %lld frame(s) %s .. %s (%zu particles in the last) in %.2f s on %d thread(s), "
                     "%llu steps\n",
                     static_cast<long long>(written),
                     expandFramePattern(pattern, std::max(s.firstFrame, resumedAt + 1)).c_str(),
                     expandFramePattern(pattern, s.lastFrame).c_str(), simulation.particleCount(), seconds, threads,
                     static_cast<unsigned long long>(totalSteps));
    }
    return 0;
}

}  // namespace windfx::cli
