#include "engine/frame_outputs.h"

#include <memory>

#include "engine/density_grid.h"
#include "engine/frame_path.h"
#include "engine/state_file.h"
#include "engine/wind_grid.h"

namespace windfx {

std::vector<std::string> FrameOutputs::framePatterns() const
{
    std::vector<std::string> patterns{points};
    if (!density.empty()) patterns.push_back(density);
    if (!wind.empty()) patterns.push_back(wind);
    return patterns;
}

void writeFrameOutputs(const FrameOutputs& outputs, SimulationState&& state, const FrameMetadata& metadata,
                       const SceneDef& scene)
{
    // The state's bytes first, while every column is at hand; it is put in place last, so it never
    // names a frame whose files are not all on disk.
    std::unique_ptr<StagedFile> stateFile;
    if (!outputs.state.empty())
        stateFile = stageStateFile(outputs.state, state, outputs.firstFrame, outputs.fingerprint);
    if (!outputs.density.empty()) {
        std::vector<DensitySource> sources;
        for (const PopulationState& p : state.populations) sources.push_back({&p.particles, p.kind});
        writeDensityFrame(expandFramePattern(outputs.density, state.frame), sources, metadata, scene.cache);
    }
    // The copy shrinks as the point grid grows: a column is freed once OpenVDB has read it.
    writeFrame(expandFramePattern(outputs.points, state.frame), state.particleSets(), metadata, scene.cache,
               &outputs.groups, [&state](FrameColumns written) {
                   for (PopulationState& p : state.populations) releaseFrameColumns(p.particles, written);
               });
    if (!outputs.wind.empty()) writeWindFrame(expandFramePattern(outputs.wind, state.frame), scene, metadata);
    if (stateFile) stateFile->commit();
}

}  // namespace windfx
