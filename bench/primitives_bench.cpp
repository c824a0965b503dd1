// Field evaluations per second for each wind primitive alone, each obstacle kind (with a
// breeze and curl noise round it), and each built-in preset's full wind: batches of 10⁶ points,
// velocity only or with the Jacobian, on 1 and 2 threads (fixed 512-point chunks, as the
// simulation evaluates them).
//
//   primitives_bench --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
//
// items_per_second is points per second of wall-clock time; docs/PERFORMANCE.md has the figures.
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>
#include <unistd.h>

#include <openvdb/openvdb.h>
#include <openvdb/tools/LevelSetSphere.h>
#include <array>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <vector>

#include "core/parallel.h"
#include "emitters/counter_rng.h"
#include "engine/scene/builtin_presets.h"
#include "engine/scene/scene.h"

namespace windfx::bench {
namespace {

constexpr std::size_t kPoints = 1000000;
constexpr std::size_t kChunk = 512;

WindTerm always(WindPrimitive p) { return WindTerm{std::move(p), TimeWindow{}, std::nullopt}; }

CurlNoiseDef threeOctaves()
{
    CurlNoiseDef d;
    d.octaves = 3;
    d.drift = {1.0, 0.0, 0.0};
    return d;
}

std::vector<WindTerm> breezeAndNoise()
{
    return {always(UniformFlow(UniformFlowDef{{2.0, 0.0, 0.5}})), always(CurlNoise(threeOctaves()))};
}

std::string levelSetFile()
{
    static const std::string path = [] {
        openvdb::initialize();
        auto grid =
            openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(1.0f, openvdb::Vec3f(0, 0, 0), 0.05f, 3.0f);
        const auto p =
            std::filesystem::temp_directory_path() / ("windfx_bench_sphere_" + std::to_string(::getpid()) + ".vdb");
        openvdb::io::File(p.string()).write(openvdb::GridCPtrVec{grid});
        return p.string();
    }();
    static const bool removeAtExit = [] {
        std::atexit([] { std::filesystem::remove(path); });
        return true;
    }();
    (void)removeAtExit;
    return path;
}

const std::vector<std::pair<std::string, std::function<WindField()>>>& fields()
{
    static const std::vector<std::pair<std::string, std::function<WindField()>>> list = [] {
        std::vector<std::pair<std::string, std::function<WindField()>>> l;
        l.emplace_back("uniform", [] { return WindField({UniformFlow(UniformFlowDef{{2, 0, 0}})}); });
        l.emplace_back("gusty_uniform", [] {
            return WindField({UniformFlow(UniformFlowDef{{2, 0, 0}, 0.3, 15, 3, 1})});
        });
        l.emplace_back("curl_noise_3_octaves", [] { return WindField({CurlNoise(threeOctaves())}); });
        l.emplace_back("evolving_curl_noise", [] {
            CurlNoiseDef d = threeOctaves();
            d.evolution = 2.0;
            return WindField({CurlNoise(d)});
        });
        l.emplace_back("vortex", [] { return WindField({LineVortex(LineVortexDef{})}); });
        l.emplace_back("vortex_ring", [] { return WindField({VortexRing(VortexRingDef{})}); });
        l.emplace_back("dust_devil", [] { return WindField({DustDevil(DustDevilDef{})}); });
        l.emplace_back("noise_in_sphere_bounds", [] {
            return WindField({WindTerm{CurlNoise(threeOctaves()), TimeWindow{}, RegionMask(RegionMaskDef{})}}, {});
        });
        l.emplace_back("sphere_obstacle", [] {
            return WindField(breezeAndNoise(), {Obstacle{SphereObstacle{{0, 0, 0}, 1.0}, 1.0}});
        });
        l.emplace_back("box_obstacle", [] {
            return WindField(breezeAndNoise(), {Obstacle{BoxObstacle{{0, 0, 0}, {1, 1, 1}}, 1.0}});
        });
        l.emplace_back("ground_obstacle", [] {
            return WindField(breezeAndNoise(), {Obstacle{GroundObstacle{-2.0}, 1.0}});
        });
        l.emplace_back("level_set_obstacle", [] {
            return WindField(breezeAndNoise(), {Obstacle{LevelSetObstacle(levelSetFile(), "", 1.0), 1.0}});
        });
        for (std::size_t k = 0; k < builtinPresets().size(); ++k) {
            l.emplace_back("preset_" + std::string(builtinPresets()[k].name),
                           [k] { return loadScene(std::string(builtinPresets()[k].name)).simulation.wind; });
        }
        return l;
    }();
    return list;
}

struct Points {
    std::vector<float> x, y, z, u, v, w;
    std::array<std::vector<float>, 9> j;
    Points() : x(kPoints), y(kPoints), z(kPoints), u(kPoints), v(kPoints), w(kPoints)
    {
        CounterRng rng(7, 0, 0);
        for (std::size_t i = 0; i < kPoints; ++i) {
            x[i] = float(rng.uniform(-3, 3)), y[i] = float(rng.uniform(-3, 3)), z[i] = float(rng.uniform(-1.5, 3));
        }
        for (auto& a : j) a.resize(kPoints);
    }
};

void BM_Field(benchmark::State& state, std::size_t index, bool jacobian)
{
    tbb::global_control threads(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(state.range(0)));
    const WindField wind = fields()[index].second();
    static Points points;
    for (auto _ : state) {
        forEachChunk(kPoints, kChunk, [&](std::size_t begin, std::size_t end) {
            const std::size_t n = end - begin;
            float* jac[9];
            for (int e = 0; e < 9; ++e) jac[e] = points.j[e].data() + begin;
            wind.sample<float>(
                1.0,
                Vec3Span<const float>{points.x.data() + begin, points.y.data() + begin, points.z.data() + begin, n},
                Vec3Span<float>{points.u.data() + begin, points.v.data() + begin, points.w.data() + begin, n},
                jacobian ? jac : nullptr);
        });
        benchmark::DoNotOptimize(points.u.data());
        benchmark::ClobberMemory();
    }
    state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * static_cast<std::int64_t>(kPoints));
}

const bool kRegistered = [] {
    for (std::size_t i = 0; i < fields().size(); ++i) {
        for (bool jacobian : {false, true}) {
            benchmark::RegisterBenchmark(
                ("BM_Field/" + fields()[i].first + (jacobian ? "/jacobian" : "/velocity")).c_str(),
                [i, jacobian](benchmark::State& s) { BM_Field(s, i, jacobian); })
                ->Arg(1)
                ->Arg(2)
                ->ArgName("threads")
                ->Unit(benchmark::kMillisecond)
                ->UseRealTime();
        }
    }
    return true;
}();

}  // namespace
}  // namespace windfx::bench
