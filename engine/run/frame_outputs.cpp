#include "engine/run/frame_outputs.h"

#include <chrono>
#include <memory>

#include "engine/cache/density_grid.h"
#include "engine/cache/frame_path.h"
#include "engine/cache/state_file.h"
#include "engine/cache/wind_grid.h"

namespace windfx {

std::vector<std::string> FrameOutputs::framePatterns() const
{
    std::vector<std::string> patterns{points};
    if (!density.empty()) patterns.push_back(density);
    if (!wind.empty()) patterns.push_back(wind);
    return patterns;
}

namespace {

double secondsSince(std::chrono::steady_clock::time_point start)
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void writeFrameFiles(const FrameOutputs& outputs, const SimulationState& state, const FrameMetadata& metadata,
                     const SceneDef& scene, StateSchedule* schedule, const std::function<void()>& released,
                     SimulationState* consumed)
{
    // Everything the files' tail needs, taken before the state is released.
    const std::int64_t frame = state.frame;
    const std::string points = expandFramePattern(outputs.points, frame);
    // The state's bytes first, while every column is at hand; it is put in place last, so it never
    // names a frame whose files are not all on disk.
    std::unique_ptr<StagedFile> stateFile;
    double stateSeconds = 0.0;
    if (!outputs.state.empty() && schedule) {
        const auto start = std::chrono::steady_clock::now();
        stateFile = stageStateFile(outputs.state, state, outputs.firstFrame, outputs.fingerprint);
        stateSeconds += secondsSince(start);
    }
    if (!outputs.density.empty())
        writeDensityFrame(expandFramePattern(outputs.density, frame), densitySources(state), metadata, scene.cache);
    // Each set is its kind's group: a lent state has a set per cohort.
    FrameGroups groups = outputs.groups;
    groups.setNames.clear();
    for (ParticleKind kind : state.particleSetKinds()) groups.setNames.emplace_back(particleKindName(kind));
    // The last columns read (the emitters, told once the grid is in the file's stream) release the
    // state: the file's flush and everything after read nothing of it.
    const ColumnsWritten read = [&released, consumed](FrameColumns columns) {
        if (consumed)
            for (PopulationState& p : consumed->populations) releaseFrameColumns(p.particles, columns);
        if (columns == FrameColumns::Emitters && released) released();
    };
    writeFrame(points, state.particleSets(), metadata, outputs.pointOptions ? *outputs.pointOptions : scene.cache,
               &groups, read);
    if (released) released();  // already told, unless the frame had no emitter column
    if (!outputs.wind.empty()) {
        writeWindFrame(expandFramePattern(outputs.wind, frame), scene.simulation.wind,
                       windFrameOptions(scene, metadata.time), metadata);
    }
    if (stateFile) {
        const auto start = std::chrono::steady_clock::now();
        stateFile->commit();
        schedule->saved(stateSeconds + secondsSince(start));
    }
}

}  // namespace

void writeFrameOutputs(const FrameOutputs& outputs, const SimulationState& state, const FrameMetadata& metadata,
                       const SceneDef& scene, StateSchedule* schedule, const std::function<void()>& released)
{
    writeFrameFiles(outputs, state, metadata, scene, schedule, released, nullptr);
}

void writeFrameOutputs(const FrameOutputs& outputs, SimulationState&& state, const FrameMetadata& metadata,
                       const SceneDef& scene, StateSchedule* schedule, const std::function<void()>& released)
{
    writeFrameFiles(outputs, state, metadata, scene, schedule, released, &state);
}

void saveRunState(const FrameOutputs& outputs, const SimulationState& state, StateSchedule& schedule)
{
    if (outputs.state.empty()) return;
    const auto start = std::chrono::steady_clock::now();
    stageStateFile(outputs.state, state, outputs.firstFrame, outputs.fingerprint)->commit();
    schedule.saved(secondsSince(start));
}

}  // namespace windfx
