// Does writing in the background hide the cache writer behind the simulation? A plain program
// (not Google Benchmark: one measurement is a whole run): a preset is run three ways, alternating,
// `repeats` times each, and the medians are printed.
//
//   simulate     advanceFrame + captureState per frame, nothing written
//   serial       the same, then the frame's files (points + resume state) written in the loop
//   background   windfx run's own frame loop (engine/run/run_scene.h): the files written by the
//                background writer while the next frame simulates
//
// write = serial − simulate is the writing's own cost; the ideal background run takes
// max(simulate, write). Files go to a ScratchFolder (bench/scratch_folder.h), removed afterwards.
//
//   background_write_bench [PRESET] [PARTICLE_SCALE] [FRAMES] [REPEATS] [THREADS] [all]
//   defaults:               smoke    4                48       5         all cores  points + state
// `all` also writes the density and wind grids, as `windfx run --density --wind`.
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "bench/scratch_folder.h"
#include "engine/cache/state_file.h"
#include "engine/run/frame_outputs.h"
#include "engine/run/run_scene.h"
#include "engine/sim/simulation.h"

namespace {

using namespace windfx;
namespace fs = std::filesystem;

enum class Mode { Simulate, Serial, Background };

struct Run {
    double seconds = 0.0;
    std::size_t particles = 0;  // in the last frame
};

bool gExtraOutputs = false;  // also the density and wind grids (--density --wind)

// What `windfx run` writes per frame: the points, the extra grids when asked, the resume state
// (saved here at every frame: the most a frame of a run writes, engine/run/state_schedule.h).
void writeFiles(const fs::path& folder, SimulationState& state, const SceneDef& scene)
{
    FrameOutputs outputs;
    outputs.points = (folder / "f.####.vdb").string();
    if (gExtraOutputs) outputs.density = (folder / "f_density.####.vdb").string();
    if (gExtraOutputs) outputs.wind = (folder / "f_wind.####.vdb").string();
    outputs.state = stateFilePath(outputs.points);
    const FrameMetadata meta{state.frame, state.time, scene.simulation.fps, scene.simulation.seed, scene.name, "", {}};
    StateSchedule schedule;
    writeFrameOutputs(outputs, std::move(state), meta, scene, &schedule);
}

Run runOnce(const SceneDef& scene, int frames, Mode mode, const fs::path& folder, int threads)
{
    fs::remove_all(folder);
    fs::create_directories(folder);
    const auto start = std::chrono::steady_clock::now();
    if (mode == Mode::Background) {
        RunSettings settings;
        settings.scene = scene;
        settings.scene.firstFrame = 1, settings.scene.lastFrame = frames;
        settings.pattern = (folder / "f.####.vdb").string();
        settings.threads = threads;
        settings.density = settings.wind = gExtraOutputs;
        const RunResult r = runScene(std::move(settings));
        return {std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), r.live};
    }
    Simulation simulation(scene.simulation);
    {
        for (int f = 0; f < frames; ++f) {
            simulation.advanceFrame();
            auto state = std::make_shared<SimulationState>(simulation.captureState());
            if (mode == Mode::Serial) writeFiles(folder, *state, scene);
        }
    }
    return {std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(),
            simulation.particleCount()};
}

double median(std::vector<double> v)
{
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv)
{
    const std::string preset = argc > 1 ? argv[1] : "smoke";
    const double scale = argc > 2 ? std::atof(argv[2]) : 4.0;
    const int frames = argc > 3 ? std::atoi(argv[3]) : 48;
    const int repeats = argc > 4 ? std::atoi(argv[4]) : 5;
    const int threads = argc > 5 && std::atoi(argv[5]) > 0 ? std::atoi(argv[5]) : tbb::info::default_concurrency();
    gExtraOutputs = argc > 6 && std::string(argv[6]) == "all";
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));

    SceneDef scene = loadScene(preset);
    scaleParticleCount(scene, scale);
    const windfx::bench::ScratchFolder scratch("background-bench");
    const fs::path folder = scratch.path() / "run";

    std::vector<double> simulate, serial, background;
    std::size_t particles = 0;
    for (int r = 0; r < repeats; ++r) {
        simulate.push_back(runOnce(scene, frames, Mode::Simulate, folder, threads).seconds);
        serial.push_back(runOnce(scene, frames, Mode::Serial, folder, threads).seconds);
        const Run b = runOnce(scene, frames, Mode::Background, folder, threads);
        background.push_back(b.seconds);
        particles = b.particles;
    }

    const double sim = median(simulate), ser = median(serial), bg = median(background);
    const double write = std::max(0.0, ser - sim), ideal = std::max(sim, write);
    std::printf(
        "preset %s, particle scale %g, %d frames, %zu particles in the last, %d thread(s), %d repeats "
        "(medians), writing %s\n",
        preset.c_str(), scale, frames, particles, threads, repeats,
        gExtraOutputs ? "points, density, wind, state" : "points, state");
    std::printf("%-34s %8.3f s\n", "simulate (nothing written)", sim);
    std::printf("%-34s %8.3f s\n", "serial (simulate, then write)", ser);
    std::printf("%-34s %8.3f s\n", "background (write while simulating)", bg);
    std::printf("%-34s %8.3f s\n", "write = serial - simulate", write);
    std::printf("%-34s %8.3f s\n", "ideal = max(simulate, write)", ideal);
    std::printf("%-34s %8.3f\n", "background / ideal", bg / ideal);
    std::printf("%-34s %8.3f\n", "serial / background", ser / bg);
    std::printf("%-34s %8.3f\n", "hidden = (serial - bg) / write", write > 0 ? (ser - bg) / write : 0.0);
    return 0;
}
