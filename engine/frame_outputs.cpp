#include "engine/frame_outputs.h"

#include <memory>
#include <type_traits>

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

namespace {

template <class... Columns>
void release(Columns&... columns)
{
    (std::decay_t<decltype(columns)>().swap(columns), ...);
}

// Frees the columns writeFrame has finished with, in every population of the frame's copy.
void releaseColumns(SimulationState& state, FrameColumns written)
{
    for (PopulationState& population : state.populations) {
        ParticleSet& p = population.particles;
        switch (written) {
            case FrameColumns::Positions:
                release(p.px, p.py, p.pz);
                break;
            case FrameColumns::Velocities:
                release(p.vx, p.vy, p.vz, p.drift);
                break;
            case FrameColumns::Ids:
                release(p.id);
                break;
            case FrameColumns::Scalars:
                release(p.age, p.life, p.pscale);
                break;
            case FrameColumns::Colours:
                release(p.cr, p.cg, p.cb);
                break;
            case FrameColumns::Rotations:
                release(p.qw, p.qx, p.qy, p.qz, p.wx, p.wy, p.wz);
                break;
            case FrameColumns::Emitters:
                release(p.emitter);
                break;
        }
    }
}

}  // namespace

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
               &outputs.groups, [&state](FrameColumns written) { releaseColumns(state, written); });
    if (!outputs.wind.empty()) writeWindFrame(expandFramePattern(outputs.wind, state.frame), scene, metadata);
    if (stateFile) stateFile->commit();
}

}  // namespace windfx
