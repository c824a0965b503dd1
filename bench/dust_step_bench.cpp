// Throughput of one dust step per second-order scheme (engine/sim/schemes/second_order_step.h through
// DustIntegrator), on 10⁵ particles spread over the built-in `smoke` preset's plume, in its wind,
// with drag D = 20 1/s and Δt = 1 / (fps · substeps): the cost of each scheme on real work.
//
//   BM_DustStep/<scheme>/threads:N   N = TBB's thread limit (tbb::global_control)
//
// Every iteration is the next step of the same particles; staggered schemes close no frame here
// (their closing half kick costs one more evaluation per frame). items_per_second is
// particle-steps per second of wall-clock time; compare with BM_AdvanceSmoke (smoke_step_bench):
// the wind evaluation is the cost, so schemes rank by evaluations (and Jacobians) per step.
#include <benchmark/benchmark.h>

#include <tbb/global_control.h>
#include <cstddef>
#include <cstdint>

#include "bench/plume_points.h"
#include "engine/scene/scene.h"
#include "engine/sim/kinds/dust_kind.h"

namespace windfx::bench {
namespace {

constexpr std::size_t kParticles = 100'000;
constexpr double kStartTime = 1.0;  // s

void BM_DustStep(benchmark::State& state, SecondOrderScheme scheme)
{
    const auto threads = static_cast<std::size_t>(state.range(0));
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    static const SceneDef scene = loadScene("smoke");
    const PlumePoints<float> plume = plumePoints<float>(scene, kParticles);
    DustDef def;
    def.method.scheme = scheme;
    DustIntegrator dust(def, scene.simulation.wind);
    ParticleSet particles(dust.tracksDrift());
    particles.resize(kParticles);
    particles.px.assign(plume.x.begin(), plume.x.end()), particles.py.assign(plume.y.begin(), plume.y.end());
    particles.pz.assign(plume.z.begin(), plume.z.end());
    const double dt = 1.0 / (scene.simulation.fps * scene.simulation.substeps);  // s

    double t = kStartTime;
    dust.step(particles, Step{t, t + dt, false});  // starts TBB's workers untimed
    t += dt;
    for (auto _ : state) {
        dust.step(particles, Step{t, t + dt, false});
        t += dt;
        benchmark::DoNotOptimize(particles.px.data());
        benchmark::ClobberMemory();
    }
    state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(kParticles));
    state.counters["solve_iterations_per_particle_step"] =
        double(dust.solveCounts().iterations) / double((state.iterations() + 1) * kParticles);
}

void threadCounts(benchmark::internal::Benchmark* b)
{
    b->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->MeasureProcessCPUTime()->Unit(benchmark::kMillisecond);
}

using S = SecondOrderScheme;
BENCHMARK_CAPTURE(BM_DustStep, forward_euler, S::ForwardEuler)->Apply(threadCounts);
BENCHMARK_CAPTURE(BM_DustStep, symplectic_euler, S::SymplecticEuler)->Apply(threadCounts);
BENCHMARK_CAPTURE(BM_DustStep, staggered_symplectic_euler, S::StaggeredSymplecticEuler)->Apply(threadCounts);
BENCHMARK_CAPTURE(BM_DustStep, rk4, S::RK4)->Apply(threadCounts);
BENCHMARK_CAPTURE(BM_DustStep, backward_euler, S::BackwardEuler)->Apply(threadCounts);
BENCHMARK_CAPTURE(BM_DustStep, trapezoidal, S::Trapezoidal)->Apply(threadCounts);
BENCHMARK_CAPTURE(BM_DustStep, implicit_compromise, S::ImplicitCompromise)->Apply(threadCounts);
BENCHMARK_CAPTURE(BM_DustStep, central_differencing, S::CentralDifferencing)->Apply(threadCounts);
BENCHMARK_CAPTURE(BM_DustStep, staggered_implicit_explicit, S::StaggeredImplicitExplicit)->Apply(threadCounts);

}  // namespace
}  // namespace windfx::bench
