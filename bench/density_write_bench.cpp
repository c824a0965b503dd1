// Cost of the extra per-frame outputs (docs/EXTRA-OUTPUTS.md), 1 and 2 threads:
//
//   BM_Density/smoke_frame72/write   the built-in `smoke` preset simulated to frame 72 (about
//                                    60 000 smoke particles), writeDensityFrame with its [cache]
//                                    options: automatic voxel size, rasterise, Blosc, fsync, rename
//   BM_Density/smoke_frame72/grid    the same frame, densityGrid only (no file)
//   BM_Density/plume_1e6/write|grid  10⁶ particles spread over the preset's plume (plume_points.h)
//                                    with the emitter's pscale spread
//   BM_WindFrame/smoke               writeWindFrame over the preset's [domain] at frame 72
//
// Files go to a fresh folder under the system's temporary directory, removed afterwards.
// Counters: points (rasterised), voxel_size_m, active_voxels, bytes (the file), points_per_second.
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>
#include <unistd.h>

#include <cstddef>
#include <exception>
#include <filesystem>
#include <string>

#include "bench/plume_points.h"
#include "bench/scratch_folder.h"
#include "emitters/counter_rng.h"
#include "engine/cache/density_grid.h"
#include "engine/cache/density_grid_vdb.h"
#include "engine/cache/wind_grid.h"
#include "engine/sim/simulation.h"

namespace windfx::bench {
namespace {

const SimulationState& smokeAtFrame72()
{
    static const SimulationState* state = [] {
        Simulation s(loadScene("smoke").simulation);
        while (s.frame() < 72) s.advanceFrame();
        return new SimulationState(s.captureState());
    }();
    return *state;
}

const ParticleSet& plumeMillion()
{
    static const ParticleSet particles = [] {
        const SceneDef scene = loadScene("smoke");
        const PlumePoints<float> points = plumePoints<float>(scene, 1'000'000);
        ParticleSet p;
        p.resize(points.size());
        p.px.assign(points.x.begin(), points.x.end()), p.py.assign(points.y.begin(), points.y.end());
        p.pz.assign(points.z.begin(), points.z.end());
        const EmitterDef& source = scene.simulation.emitters.at(0).def;
        for (std::size_t i = 0; i < p.size(); ++i) {
            CounterRng rng(/*seed=*/3, /*emitter=*/0, i);
            p.pscale[i] =
                static_cast<float>(source.pscale * rng.uniform(1.0 - source.pscaleSpread, 1.0 + source.pscaleSpread));
            p.id[i] = static_cast<std::int64_t>(i);
        }
        return p;
    }();
    return particles;
}

void BM_Density(benchmark::State& state, bool smokeFrame, bool write)
{
    const tbb::global_control threads(tbb::global_control::max_allowed_parallelism,
                                      static_cast<std::size_t>(state.range(0)));
    const SceneDef scene = loadScene("smoke");
    std::vector<DensitySource> sources;
    if (smokeFrame) {
        sources = densitySources(smokeAtFrame72());
    } else {
        sources = {{&plumeMillion(), ParticleKind::Smoke}};
    }
    const FrameMetadata metadata{72, 3.0, scene.simulation.fps, scene.simulation.seed, scene.name, "", {}};
    const ScratchFolder folder("density-bench");
    const std::filesystem::path file = folder.path() / "smoke_density.0072.vdb";
    const openvdb::FloatGrid::Ptr grid = densityGrid(sources, scene.cache);  // untimed: the counters' grid
    try {
        if (write) writeDensityFrame(file, sources, metadata, scene.cache);  // first touch, untimed
        for (auto _ : state) {
            if (write) {
                writeDensityFrame(file, sources, metadata, scene.cache);
            } else {
                benchmark::DoNotOptimize(densityGrid(sources, scene.cache));
            }
        }
    } catch (const std::exception& e) {
        state.SkipWithError(e.what());
        return;
    }
    const auto points = static_cast<double>(grid->metaValue<std::int64_t>("point_count"));
    state.counters["points"] = points;
    state.counters["voxel_size_m"] = grid->voxelSize()[0];
    state.counters["active_voxels"] = static_cast<double>(grid->activeVoxelCount());
    if (write) state.counters["bytes"] = static_cast<double>(std::filesystem::file_size(file));
    state.counters["points_per_second"] =
        benchmark::Counter(static_cast<double>(state.iterations()) * points, benchmark::Counter::kIsRate);
}

void BM_WindFrame(benchmark::State& state)
{
    const tbb::global_control threads(tbb::global_control::max_allowed_parallelism,
                                      static_cast<std::size_t>(state.range(0)));
    const SceneDef scene = loadScene("smoke");
    const FrameMetadata metadata{72, 3.0, scene.simulation.fps, scene.simulation.seed, scene.name, "", {}};
    const ScratchFolder folder("density-bench");
    const std::filesystem::path file = folder.path() / "smoke_wind.0072.vdb";
    for (auto _ : state) writeWindFrame(file, scene.simulation.wind, windFrameOptions(scene, metadata.time), metadata);
    state.counters["voxels"] = static_cast<double>(windGridVoxelCount(windFrameOptions(scene, 3.0)));
    state.counters["bytes"] = static_cast<double>(std::filesystem::file_size(file));
}

void threadCounts(benchmark::internal::Benchmark* b)
{
    b->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->MeasureProcessCPUTime()->Unit(benchmark::kMillisecond);
}

BENCHMARK_CAPTURE(BM_Density, smoke_frame72_grid, true, false)->Apply(threadCounts);
BENCHMARK_CAPTURE(BM_Density, smoke_frame72_write, true, true)->Apply(threadCounts);
BENCHMARK_CAPTURE(BM_Density, plume_1e6_grid, false, false)->Apply(threadCounts);
BENCHMARK_CAPTURE(BM_Density, plume_1e6_write, false, true)->Apply(threadCounts);
BENCHMARK(BM_WindFrame)->Apply(threadCounts);

}  // namespace
}  // namespace windfx::bench
