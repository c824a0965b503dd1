// windfx field: the wind of a preset at one frame as an OpenVDB Vec3SGrid named "vel".
#include <cstdio>
#include <filesystem>

#include "core/errors.h"
#include "engine/cache/frame_writer.h"
#include "engine/cache/wind_grid.h"
#include "engine/cli/commands.h"
#include "engine/scene/scene.h"
#include "engine/sim/frame_clock.h"

namespace windfx::cli {

int fieldCommand(const FieldOptions& options)
{
    const SceneDef scene = loadScene(options.preset, options.sets);
    if (options.frame < 0) throw InputError("--frame " + std::to_string(options.frame) + ": expected a frame >= 0");
    if (options.voxelSize < 0 || !std::isfinite(options.voxelSize)) {
        throw InputError("--voxel-size " + std::to_string(options.voxelSize) + ": expected a size > 0 in metres");
    }
    const std::filesystem::path out(options.out);
    if (out.extension() != ".vdb") throw InputError("--out " + options.out + ": the file must end in .vdb");
    WindGridOptions grid;
    grid.min = scene.simulation.domainMin, grid.max = scene.simulation.domainMax;
    grid.voxelSize = options.voxelSize;
    grid.time = FrameClock(scene.simulation.fps, scene.simulation.substeps).frameTime(options.frame);
    checkOutputDirectory(out.parent_path());
    writeWindGrid(
        out, scene.simulation.wind, grid,
        FrameMetadata{options.frame, grid.time, scene.simulation.fps, scene.simulation.seed, scene.name, "", {}});
    if (!options.quiet) {
        std::fprintf(stderr, "windfx: wrote %s: vel (Vec3SGrid), voxel size %g m, frame %lld (t = %g s)\n",
                     options.out.c_str(), windGridVoxelSize(grid), static_cast<long long>(options.frame), grid.time);
    }
    return 0;
}

}  // namespace windfx::cli
