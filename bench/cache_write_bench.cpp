// Throughput and size of one cache frame, writeFrame (engine/cache/frame_writer.h): 10⁵ and 10⁶ smoke
// particles over the built-in `smoke` preset's plume, with its cache options (automatic voxel
// size, about 8 points per voxel), written to a fresh folder under the system's temporary
// directory ($TMPDIR, else /tmp) that is removed afterwards.
//
//   BM_WriteFrame/auto_voxel/points:N   the preset's options: the voxel size chosen per frame
//   BM_WriteFrame/fixed_voxel/points:N  that same voxel size given up front, so the difference is
//                                       the cost of choosing it (chooseVoxelSize)
//
//   BM_WriteFrameCodecs/<codecs>/points:N   the fixed voxel size with one [cache] codec changed
//                                       from the defaults (or all of them, `smallest`), to measure
//                                       each codec's bytes/point; these particles also carry a
//                                       colour spread like the preset emitter's (color_spread)
//
// A write is the whole of writeFrame: choosing the voxel size, building the point-index and
// point-data grids, Blosc compression, the fsync of the file and its folder, and the rename.
// Counters: points_per_second (wall clock), bytes_per_point (the finished file's size / N) and
// voxel_size_m (the automatic voxel size, m).
#include <benchmark/benchmark.h>
#include <openvdb/openvdb.h>

#include <unistd.h>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <filesystem>
#include <string>

#include "bench/plume_particles.h"
#include "bench/scratch_folder.h"
#include "emitters/counter_rng.h"
#include "engine/cache/frame_writer.h"
#include "engine/scene/scene.h"
#include "engine/sim/kinds/smoke_kind.h"
#include "engine/sim/particles/particle_set.h"

namespace windfx::bench {
namespace {

constexpr double kTime = 1.0;  // s: the frame's time

// The frame's particles: bench/plume_particles.h, as the other cache benchmarks use them.
void BM_WriteFrame(benchmark::State& state, bool fixedVoxel)
{
    const auto n = static_cast<std::size_t>(state.range(0));
    static const SceneDef scene = loadScene("smoke");
    const ParticleSet particles = plumeParticles(scene, n, kTime);
    const FrameMetadata metadata{/*frame=*/24, kTime, scene.simulation.fps, scene.simulation.seed, scene.name,
                                 "",           {}};
    openvdb::initialize();
    const double voxelSize = chooseVoxelSize(particles, scene.cache);  // m
    CacheOptions options = scene.cache;
    if (fixedVoxel) options.voxelSize = voxelSize;
    const ScratchFolder folder("cache-bench");
    const std::filesystem::path file = folder.path() / "smoke.0024.vdb";
    try {
        writeFrame(file, particles, metadata,
                   options);  // first touch of the file and folder, untimed
        for (auto _ : state) writeFrame(file, particles, metadata, options);
    } catch (const std::exception& e) {
        state.SkipWithError(e.what());
        return;
    }
    const auto bytes = static_cast<double>(std::filesystem::file_size(file));
    state.counters["points_per_second"] = benchmark::Counter(
        static_cast<double>(state.iterations()) * static_cast<double>(n), benchmark::Counter::kIsRate);
    state.counters["bytes_per_point"] = bytes / static_cast<double>(n);
    state.counters["voxel_size_m"] = voxelSize;
}

/// The preset emitter's colour, its brightness spread per particle as the emitter spreads it, so
/// the colour codecs compress realistic data rather than one constant.
void spreadColours(const SceneDef& scene, ParticleSet& particles)
{
    const EmitterDef& source = scene.simulation.emitters.at(0).def;
    for (std::size_t i = 0; i < particles.size(); ++i) {
        CounterRng rng(/*seed=*/3, /*emitter=*/0, i);
        const double brightness = rng.uniform(1.0 - source.colorSpread, 1.0 + source.colorSpread);
        particles.cr[i] = static_cast<float>(source.color.x * brightness);
        particles.cg[i] = static_cast<float>(source.color.y * brightness);
        particles.cb[i] = static_cast<float>(source.color.z * brightness);
    }
}

void BM_WriteFrameCodecs(benchmark::State& state, CacheOptions codecs)
{
    const auto n = static_cast<std::size_t>(state.range(0));
    static const SceneDef scene = loadScene("smoke");
    ParticleSet particles = plumeParticles(scene, n, kTime);
    spreadColours(scene, particles);
    const FrameMetadata metadata{/*frame=*/24, kTime, scene.simulation.fps, scene.simulation.seed, scene.name,
                                 "",           {}};
    openvdb::initialize();
    codecs.voxelSize = chooseVoxelSize(particles, scene.cache);  // m
    const ScratchFolder folder("cache-bench");
    const std::filesystem::path file = folder.path() / "smoke.0024.vdb";
    try {
        writeFrame(file, particles, metadata, codecs);  // first touch of the file and folder, untimed
        for (auto _ : state) writeFrame(file, particles, metadata, codecs);
    } catch (const std::exception& e) {
        state.SkipWithError(e.what());
        return;
    }
    const auto bytes = static_cast<double>(std::filesystem::file_size(file));
    state.counters["points_per_second"] = benchmark::Counter(
        static_cast<double>(state.iterations()) * static_cast<double>(n), benchmark::Counter::kIsRate);
    state.counters["bytes_per_point"] = bytes / static_cast<double>(n);
}

CacheOptions withCodecs(PositionCodec p, VectorCodec v, ColorCodec c, ScalarCodec s)
{
    CacheOptions options;
    options.positionCodec = p, options.velocityCodec = v, options.colorCodec = c, options.scalarCodec = s;
    return options;
}

void pointCounts(benchmark::internal::Benchmark* b)
{
    b->ArgName("points")->Arg(100'000)->Arg(1'000'000)->UseRealTime()->MeasureProcessCPUTime()->Unit(
        benchmark::kMillisecond);
}

BENCHMARK_CAPTURE(BM_WriteFrame, auto_voxel, false)->Apply(pointCounts);
BENCHMARK_CAPTURE(BM_WriteFrame, fixed_voxel, true)->Apply(pointCounts);

using PC = PositionCodec;
using VC = VectorCodec;
using CC = ColorCodec;
using SC = ScalarCodec;
void codecPointCounts(benchmark::internal::Benchmark* b)
{
    b->ArgName("points")->Arg(100'000)->UseRealTime()->MeasureProcessCPUTime()->Unit(benchmark::kMillisecond);
}
BENCHMARK_CAPTURE(BM_WriteFrameCodecs, defaults, withCodecs(PC::Fixed16, VC::Float, CC::Float, SC::Float))
    ->Apply(codecPointCounts);
BENCHMARK_CAPTURE(BM_WriteFrameCodecs, position_fixed8, withCodecs(PC::Fixed8, VC::Float, CC::Float, SC::Float))
    ->Apply(codecPointCounts);
BENCHMARK_CAPTURE(BM_WriteFrameCodecs, position_float, withCodecs(PC::Float, VC::Float, CC::Float, SC::Float))
    ->Apply(codecPointCounts);
BENCHMARK_CAPTURE(BM_WriteFrameCodecs, velocity_half, withCodecs(PC::Fixed16, VC::Half, CC::Float, SC::Float))
    ->Apply(codecPointCounts);
BENCHMARK_CAPTURE(BM_WriteFrameCodecs, color_half, withCodecs(PC::Fixed16, VC::Float, CC::Half, SC::Float))
    ->Apply(codecPointCounts);
BENCHMARK_CAPTURE(BM_WriteFrameCodecs, color_unit8, withCodecs(PC::Fixed16, VC::Float, CC::Unit8, SC::Float))
    ->Apply(codecPointCounts);
BENCHMARK_CAPTURE(BM_WriteFrameCodecs, color_unit16, withCodecs(PC::Fixed16, VC::Float, CC::Unit16, SC::Float))
    ->Apply(codecPointCounts);
BENCHMARK_CAPTURE(BM_WriteFrameCodecs, scalar_half, withCodecs(PC::Fixed16, VC::Float, CC::Float, SC::Half))
    ->Apply(codecPointCounts);
BENCHMARK_CAPTURE(BM_WriteFrameCodecs, smallest, withCodecs(PC::Fixed8, VC::Half, CC::Unit8, SC::Half))
    ->Apply(codecPointCounts);

}  // namespace
}  // namespace windfx::bench
