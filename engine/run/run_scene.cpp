#include "engine/run/run_scene.h"

#include <tbb/global_control.h>
#include <tbb/info.h>

#include <chrono>
#include <exception>
#include <filesystem>
#include <memory>
#include <optional>
#include <type_traits>
#include <utility>
#include <variant>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "engine/cache/frame_path.h"
#include "engine/cache/frame_writer.h"
#include "engine/cache/shard_parts.h"
#include "engine/run/background_writer.h"
#include "engine/run/frame_outputs.h"
#include "engine/run/resume.h"

namespace windfx {

namespace {

FrameMetadata frameMetadata(std::int64_t frame, double time, const SceneDef& scene, const std::string& steps,
                            Shard shard, bool density)
{
    FrameMetadata meta;
    meta.frame = frame, meta.time = time, meta.fps = scene.simulation.fps, meta.seed = scene.simulation.seed;
    meta.preset = scene.name, meta.substeps = steps;
    if (shard.count > 1) {
        std::vector<std::string> emitters;
        for (const EmitterEntry& e : scene.simulation.emitters) emitters.push_back(e.def.name);
        meta.extra = partMetadata(shard, scene.cache, emitters, density);
    }
    return meta;
}

// Where each frame's files go. A shard writes its part of the points, lossless, for `windfx merge`
// (shard_parts.h), which also writes the density from the merged points; the wind is the same in
// every shard, so shard 0 alone writes it, as the whole run would.
FrameOutputs frameOutputs(const RunSettings& settings)
{
    const Shard shard = settings.shard;
    FrameOutputs outputs;
    const std::string part =
        shard.count > 1 ? partFramePattern(settings.pattern, shard.rank, shard.count) : settings.pattern;
    outputs.points = part;
    if (shard.count > 1) outputs.pointOptions = partCacheOptions(settings.scene.cache);
    if (settings.density && shard.count <= 1) outputs.density = derivedFramePattern(settings.pattern, "density");
    if (settings.wind && shard.rank == 0) outputs.wind = derivedFramePattern(settings.pattern, "wind");
    outputs.state = stateFilePath(part);
    outputs.fingerprint = runFingerprint(settings.scene, outputs);
    outputs.firstFrame = settings.scene.firstFrame;
    return outputs;
}

// Everything the settings name, checked before the first file is touched.
void checkSettings(RunSettings& settings)
{
    const SceneDef& scene = settings.scene;
    if (settings.threads < 0)
        throw InputError("--threads " + std::to_string(settings.threads) + ": expected N >= 1 (or 0 for all cores)");
    const std::uint32_t cohorts = scene.simulation.timeStep.cohorts;
    if (settings.shard.count > cohorts) {
        throw InputError("--shard " + std::to_string(settings.shard.rank) + "/" + std::to_string(settings.shard.count) +
                         ": the preset's [time_step] cohorts = " + std::to_string(cohorts) +
                         " splits a run into at most " + std::to_string(cohorts) + " shards");
    }
    if (settings.pattern.empty()) settings.pattern = "cache/" + scene.name + ".####.vdb";
    checkFramePattern(settings.pattern);
    checkOutputDirectory(std::filesystem::path(expandFramePattern(settings.pattern, scene.firstFrame)).parent_path());
}

// Restores the simulation from the resume state, or clears a stale one. Returns the saved run's
// last frame, or -1 when starting afresh. A complete run is restored too: nothing is left to
// simulate, but an MPI rank still takes its part in the job's merge.
std::int64_t startFrom(Simulation& simulation, const FrameOutputs& outputs, std::optional<SavedRun>& saved,
                       const RunSettings& settings, const RunObserver& observer)
{
    auto note = [&](const std::string& text) {
        if (observer.note) observer.note(text);
    };
    if (!saved) {
        std::error_code ignored;
        std::filesystem::remove(outputs.state, ignored);  // a fresh run never continues an older one
        if (settings.resume)
            note("nothing to resume in " + outputs.state.parent_path().string() + ": starting at the beginning");
        return -1;
    }
    const std::int64_t after = saved->state.frame;
    const std::int64_t savedFirst = saved->firstFrame;
    simulation.restoreState(std::move(saved->state));
    if (after >= settings.scene.lastFrame)
        note("nothing to resume: frames " + expandFramePattern(settings.pattern, savedFirst) + " .. " +
             expandFramePattern(settings.pattern, after) + " are complete");
    else
        note("resuming after frame " + std::to_string(after) + " (" + std::to_string(simulation.particleCount()) +
             " particles)");
    return after;
}

}  // namespace

RunResult runScene(RunSettings settings, const RunObserver& observer)
{
    checkSettings(settings);
    const SceneDef& scene = settings.scene;
    FrameOutputs outputs = frameOutputs(settings);
    std::optional<SavedRun> saved;
    if (settings.resume) saved = stateToResume(outputs, scene.firstFrame, settings.mergedPattern);
    if (saved) outputs.firstFrame = saved->firstFrame;  // the state keeps naming all its frames

    RunResult result;
    result.pattern = settings.pattern;
    result.firstFrame = scene.firstFrame, result.lastFrame = scene.lastFrame;
    result.threads = settings.threads > 0 ? settings.threads : tbb::info::default_concurrency();
    result.maxParticles = scene.simulation.maxParticles;
    tbb::global_control threadLimit(tbb::global_control::max_allowed_parallelism,
                                    static_cast<std::size_t>(result.threads));
    reportFileSizeLimitAsError();
    const auto start = std::chrono::steady_clock::now();

    Simulation simulation(scene.simulation, settings.shard);
    // The default mode writes from a copy while the next frame simulates: smoke's v kept, so the
    // writer samples no wind. --low-memory writes from the particles themselves: v found from the
    // wind, 12 bytes a smoke particle less.
    if (!settings.lowMemory) simulation.keepSmokeVelocity();
    removeStaleTemporaries(outputs, scene.firstFrame, scene.lastFrame);
    result.resumedAfter = startFrom(simulation, outputs, saved, settings, observer);
    result.alreadyComplete = result.resumedAfter >= scene.lastFrame;
    const std::int64_t resumedAt = simulation.frame();
    for (ParticleKind kind : simulation.kinds()) outputs.groups.setNames.emplace_back(particleKindName(kind));
    for (const EmitterEntry& e : scene.simulation.emitters) outputs.groups.emitterNames.push_back(e.def.name);

    if (observer.started) observer.started(scene.lastFrame - resumedAt);
    StateSchedule stateSchedule(settings.stateSaveRatio);
    bool lastStateSaved = true;  // the state of the last frame written is saved
    // --low-memory gives each frame's memory back; the default keeps it for the next frame.
    BackgroundWriter writer(/*giveMemoryBack=*/settings.lowMemory);
    auto copy = std::make_shared<SimulationState>();  // the default mode's frame in flight
    // A write error surfaces at the next frame (or the end) and stops the run; the frames before
    // it, and the resume state that names them, are whole.
    auto waitForWriter = [&](bool released = false) {
        try {
            if (released)
                writer.waitForRelease();
            else
                writer.wait();
        } catch (const RuntimeError& e) {
            throw RuntimeError(std::string(e.what()) +
                               "; the frames before it are complete, fix the cause and run "
                               "again with --resume");
        }
    };
    auto stopRequested = [&] { return observer.stopRequested && observer.stopRequested(); };
    while (simulation.frame() < scene.lastFrame && !stopRequested()) {
        simulation.advanceFrame();
        const std::int64_t f = simulation.frame();
        const std::string steps = simulation.describeSteps();
        for (int k : simulation.lastFrameStats().steps) result.steps += static_cast<std::uint64_t>(k);
        // Asked once the last frame's writing is over, so its save has been counted.
        auto saveStateOf = [&] {
            StateSchedule* save = stateSchedule.due(f, scene.lastFrame) ? &stateSchedule : nullptr;
            lastStateSaved = save != nullptr;
            return save;
        };
        if (f >= scene.firstFrame && settings.lowMemory) {
            StateSchedule* saveState = saveStateOf();
            // No copy: the frame is written from the particles themselves, which go back after.
            SimulationState state = simulation.lendState();
            const FrameMetadata meta = frameMetadata(f, state.time, scene, steps, settings.shard, settings.density);
            writer.submit([&state, meta, &outputs, &scene, saveState, &writer] {
                writeFrameOutputs(outputs, state, meta, scene, saveState, [&writer] { writer.release(); });
            });
            std::exception_ptr failed;
            try {
                waitForWriter(/*released=*/true);  // the particles are read; their files finish meanwhile
            } catch (...) {
                failed = std::current_exception();
            }
            simulation.takeBackState(std::move(state));
            if (failed) std::rethrow_exception(failed);
        } else if (f >= scene.firstFrame) {
            // At most one frame's copy in flight, the only extra memory: the last one has been read
            // (its files may still be finishing), so its columns take this one. Made in parallel
            // into the same mapped columns every frame, the copy faults in no new pages; freed and
            // mapped again every frame, it made `run smoke --particle-scale 160` 17 % slower.
            waitForWriter(/*released=*/true);
            StateSchedule* saveState = saveStateOf();
            simulation.captureState(*copy);
            const FrameMetadata meta = frameMetadata(f, copy->time, scene, steps, settings.shard, settings.density);
            writer.submit([state = copy, meta, &outputs, &scene, saveState, &writer] {
                writeFrameOutputs(outputs, std::as_const(*state), meta, scene, saveState,
                                  [&writer] { writer.release(); });
            });
        }
        if (f >= scene.firstFrame) {
            ++result.written;
            for (const std::string& p : outputs.framePatterns()) result.files.push_back(expandFramePattern(p, f));
        }
        if (observer.frameDone)
            observer.frameDone({f, f - resumedAt, scene.lastFrame - resumedAt, simulation.particleCount(), steps});
    }
    waitForWriter();
    writer.finish();
    if (!lastStateSaved) {
        // Stopped between saves: the state of the last frame written, so a resume starts there.
        SimulationState state = simulation.lendState();
        std::exception_ptr failed;
        try {
            saveRunState(outputs, state, stateSchedule);
        } catch (...) {
            failed = std::current_exception();
        }
        simulation.takeBackState(std::move(state));
        if (failed) std::rethrow_exception(failed);
    }

    result.frame = simulation.frame();
    result.stopped = simulation.frame() < scene.lastFrame;
    result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    result.writerBusy = writer.busySeconds(), result.waitedForWriter = writer.waitedSeconds();
    result.live = simulation.particleCount();
    result.born = simulation.totalBorn();
    result.deaths = simulation.deaths();
    result.collisions = simulation.collisions();
    const std::vector<std::uint64_t> hits = simulation.hitsPerObstacle();
    const std::vector<Obstacle>& obstacles = scene.simulation.wind.obstacles();
    for (std::size_t k = 0; k < obstacles.size(); ++k) {
        const char* shape = std::visit(
            [](const auto& s) {
                using S = std::decay_t<decltype(s)>;
                return std::is_same_v<S, SphereObstacle>   ? "sphere"
                       : std::is_same_v<S, BoxObstacle>    ? "box"
                       : std::is_same_v<S, GroundObstacle> ? "ground"
                                                           : "level_set";
            },
            obstacles[k].shape);
        result.obstacles.push_back({shape, obstacles[k].moves(), k < hits.size() ? hits[k] : 0});
    }
    result.kinds = simulation.kinds();
    result.lastFrameStats = simulation.lastFrameStats();
    return result;
}

std::vector<std::int64_t> mergeFramesOfRank(const std::string& pattern, std::int64_t first, std::int64_t last,
                                            std::uint32_t rank, std::uint32_t ranks)
{
    std::vector<std::int64_t> merged;
    for (std::int64_t f = first; f <= last; ++f) {
        if (static_cast<std::uint64_t>(f - first) % ranks != rank) continue;
        std::error_code ec;
        if (!std::filesystem::exists(expandFramePattern(partFramePattern(pattern, 0, ranks), f), ec) &&
            std::filesystem::exists(expandFramePattern(pattern, f), ec))
            continue;  // merged before a resume
        const MergedFrame m = mergeFrame(pattern, f);
        for (const std::filesystem::path& p : m.partFiles) std::filesystem::remove(p);
        merged.push_back(f);
    }
    return merged;
}

}  // namespace windfx
