#include "engine/frame_outputs.h"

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

void writeFrameOutputs(const FrameOutputs& outputs, const SimulationState& state, const FrameMetadata& metadata,
                       const SceneDef& scene)
{
    writeFrame(expandFramePattern(outputs.points, state.frame), state.particleSets(), metadata, scene.cache,
               &outputs.groups);
    if (!outputs.density.empty()) {
        std::vector<DensitySource> sources;
        for (const PopulationState& p : state.populations) sources.push_back({&p.particles, p.kind});
        writeDensityFrame(expandFramePattern(outputs.density, state.frame), sources, metadata, scene.cache);
    }
    if (!outputs.wind.empty()) writeWindFrame(expandFramePattern(outputs.wind, state.frame), scene, metadata);
    if (!outputs.state.empty()) writeStateFile(outputs.state, state, outputs.firstFrame, outputs.fingerprint);
}

}  // namespace windfx
