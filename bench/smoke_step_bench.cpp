// Throughput of one smoke integration step, advanceSmoke (engine/sim/kinds/smoke_kind.h), on 10⁶
// particles spread over the built-in `smoke` preset's plume, in its wind, with its step
// Δt = 1 / (fps · substeps).
//
//   BM_AdvanceSmoke/{euler,rk2}/threads:N   N = TBB's thread limit (tbb::global_control)
//
// Every iteration is the next step of the same particles, at t, t + Δt, t + 2Δt, …, as in a
// simulation. Euler samples the wind once per particle and step, RK2 twice, neither with the
// Jacobian; compare with BM_SampleFloat/velocity in field_bench.cpp.
// items_per_second is particle-steps per second of wall-clock time.
#include <benchmark/benchmark.h>

#include <tbb/global_control.h>
#include <cstddef>
#include <cstdint>

#include "bench/plume_points.h"
#include "engine/scene/scene.h"
#include "engine/sim/kinds/smoke_kind.h"

namespace windfx::bench {
namespace {

constexpr std::size_t kParticles = 1'000'000;
constexpr double kStartTime = 1.0;  // s

void BM_AdvanceSmoke(benchmark::State& state, FirstOrderScheme scheme)
{
    const auto threads = static_cast<std::size_t>(state.range(0));
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    static const SceneDef scene = loadScene("smoke");
    PlumePoints<float> particles = plumePoints<float>(scene, kParticles);
    const double dt = 1.0 / (scene.simulation.fps * scene.simulation.substeps);  // s

    double t = kStartTime;
    advanceSmoke(scheme, scene.simulation.wind, particles.span(), t, dt);  // starts TBB's workers untimed
    t += dt;
    for (auto _ : state) {
        advanceSmoke(scheme, scene.simulation.wind, particles.span(), t, dt);
        t += dt;
        benchmark::DoNotOptimize(particles.x.data());
        benchmark::ClobberMemory();
    }
    state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(kParticles));
}

void threadCounts(benchmark::internal::Benchmark* b)
{
    b->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->MeasureProcessCPUTime()->Unit(benchmark::kMillisecond);
}

BENCHMARK_CAPTURE(BM_AdvanceSmoke, euler, FirstOrderScheme::Euler)->Apply(threadCounts);
BENCHMARK_CAPTURE(BM_AdvanceSmoke, rk2, FirstOrderScheme::RK2)->Apply(threadCounts);

}  // namespace
}  // namespace windfx::bench
