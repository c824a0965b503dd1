// Throughput of the wind's batch evaluation, WindField::sample<float>, on the built-in `smoke`
// preset (a uniform breeze plus three octaves of curl noise), for points spread over its plume.
//
//   BM_SampleFloat/{velocity,jacobian}          the batch float path, one call, one thread
//   BM_SampleFloatParallel/{velocity,jacobian}  the same, split with forEachChunk over all threads
//   BM_SampleDouble/{velocity,jacobian}         the batch path in double precision, one thread
//   BM_SampleAtScalar                           baseline: WindField::sampleAt once per point
//                                               (double, always velocity and Jacobian)
//
// items_per_second is field evaluations (points) per second of wall-clock time.
// docs/PERFORMANCE.md holds the figures and the command that produced them.
#include <benchmark/benchmark.h>

#include <tbb/info.h>
#include <array>
#include <cstddef>
#include <vector>

#include "bench/plume_points.h"
#include "core/parallel.h"
#include "engine/scene/scene.h"

namespace windfx::bench {
namespace {

constexpr double kTime = 1.0;        // s: the evaluation time, mid-way through the preset
constexpr std::size_t kChunk = 512;  // points per parallel task, as in engine/sim/kinds/smoke_kind.cpp

const SceneDef& smokeScene()
{
    static const SceneDef scene = loadScene("smoke");
    return scene;
}

/// Output arrays of one batch: u and, when asked for, the nine Jacobian entries.
template <class T>
struct Outputs {
    std::vector<T> ux, uy, uz;
    std::array<std::vector<T>, 9> j;
    std::array<T*, 9> jPointers{};

    Outputs(std::size_t n, bool withJacobian) : ux(n), uy(n), uz(n)
    {
        if (!withJacobian) return;
        for (int e = 0; e < 9; ++e) {
            j[e].resize(n);
            jPointers[e] = j[e].data();
        }
    }
    Vec3Span<T> u() { return {ux.data(), uy.data(), uz.data(), ux.size()}; }
    T* const* jacobian() { return j[0].empty() ? nullptr : jPointers.data(); }
};

template <class T>
void sampleBatch(benchmark::State& state, bool withJacobian)
{
    const auto n = static_cast<std::size_t>(state.range(0));
    const WindField& wind = smokeScene().simulation.wind;
    const PlumePoints<T> points = plumePoints<T>(smokeScene(), n);
    Outputs<T> out(n, withJacobian);
    for (auto _ : state) {
        wind.sample<T>(kTime, points.span(), out.u(), out.jacobian());
        benchmark::DoNotOptimize(out.ux.data());
        benchmark::ClobberMemory();
    }
    state.SetItemsProcessed(state.iterations() * state.range(0));
}

void BM_SampleFloat(benchmark::State& state, bool withJacobian) { sampleBatch<float>(state, withJacobian); }

void BM_SampleDouble(benchmark::State& state, bool withJacobian) { sampleBatch<double>(state, withJacobian); }

void BM_SampleFloatParallel(benchmark::State& state, bool withJacobian)
{
    const auto n = static_cast<std::size_t>(state.range(0));
    const WindField& wind = smokeScene().simulation.wind;
    const PlumePoints<float> points = plumePoints<float>(smokeScene(), n);
    Outputs<float> out(n, withJacobian);
    const auto run = [&] {
        forEachChunk(n, kChunk, [&](std::size_t begin, std::size_t end) {
            const std::size_t count = end - begin;
            float* jacobian[9];
            if (withJacobian) {
                for (int e = 0; e < 9; ++e) jacobian[e] = out.jPointers[e] + begin;
            }
            wind.sample<float>(kTime, points.span().subspan(begin, count), out.u().subspan(begin, count),
                               withJacobian ? jacobian : nullptr);
        });
    };
    run();  // starts TBB's worker threads outside the timed loop
    for (auto _ : state) {
        run();
        benchmark::DoNotOptimize(out.ux.data());
        benchmark::ClobberMemory();
    }
    state.SetItemsProcessed(state.iterations() * state.range(0));
    state.counters["threads"] = static_cast<double>(tbb::info::default_concurrency());
}

// The scalar baseline: what a caller gets by evaluating point by point in double precision
// through the one-point API. sampleAt always returns the Jacobian, so the like-for-like batch
// figure is BM_SampleFloat/jacobian.
void BM_SampleAtScalar(benchmark::State& state)
{
    const auto n = static_cast<std::size_t>(state.range(0));
    const WindField& wind = smokeScene().simulation.wind;
    const PlumePoints<double> points = plumePoints<double>(smokeScene(), n);
    for (auto _ : state) {
        double sum = 0.0;
        for (std::size_t i = 0; i < n; ++i) {
            const WindSample s = wind.sampleAt(Vec3d{points.x[i], points.y[i], points.z[i]}, kTime);
            sum += s.velocity.x() + s.jacobian(0, 0);
        }
        benchmark::DoNotOptimize(sum);
    }
    state.SetItemsProcessed(state.iterations() * state.range(0));
}

// 10⁵ and 10⁶ points. Rates use the wall clock, so a parallel run's rate is what its caller
// waits for; the parallel variants report the whole process's CPU time beside it.
void pointCounts(benchmark::internal::Benchmark* b)
{
    b->ArgName("points")->Arg(100'000)->Arg(1'000'000)->UseRealTime()->Unit(benchmark::kMillisecond);
}

BENCHMARK_CAPTURE(BM_SampleFloat, velocity, false)->Apply(pointCounts);
BENCHMARK_CAPTURE(BM_SampleFloat, jacobian, true)->Apply(pointCounts);
BENCHMARK_CAPTURE(BM_SampleFloatParallel, velocity, false)->Apply(pointCounts)->MeasureProcessCPUTime();
BENCHMARK_CAPTURE(BM_SampleFloatParallel, jacobian, true)->Apply(pointCounts)->MeasureProcessCPUTime();
BENCHMARK_CAPTURE(BM_SampleDouble, velocity, false)->Apply(pointCounts);
BENCHMARK_CAPTURE(BM_SampleDouble, jacobian, true)->Apply(pointCounts);
BENCHMARK(BM_SampleAtScalar)->Apply(pointCounts);

}  // namespace
}  // namespace windfx::bench
