// Peak memory per live smoke particle (issue 7's target: ≤ 80 bytes at 10⁷), held the way
// `windfx run` holds them: a Simulation of the `smoke` preset with its particle columns and
// scratch, the captureState() copy handed to a BackgroundWriter, and writeFrameOutputs (the resume
// state staged, then the points frame with its groups, freeing the copy's columns as the grid takes
// them in) running while the next frame simulates. A plain
// program: one measurement is one run.
//
// The smoke population is filled with N particles over the preset's plume (bench/plume_particles.h,
// ages at most 0.9 of their lives so none dies of age in the frames run) through captureState,
// the particle columns and restoreState, then the run loop of engine/cli/run_command.cpp goes:
// advance; wait for the writer; capture; submit; … Peak RSS is read per phase from
// /proc/self/status (VmHWM), reset between phases by writing 5 to /proc/self/clear_refs, and
// divided by the live particle count.
//
// After the run a breakdown: every column of the live set and of the copy (size and capacity),
// and OpenVDB's grid build on the copy, step by step, with OpenVDB's memUsage() of the index and
// point grids and the resident growth after each step: what each attribute costs. (It gathers
// copies, as writeFrame did until 2026-12-16; writeFrame now reads the columns in place and the
// writer frees its copy's columns as they are written, so the run's peak above is lower than a
// copy plus this build.)
//
//   memory_bench [PARTICLES] [FRAMES] [THREADS] [trim] [low-memory]
//   defaults:     10000000    3        all cores
//   memory_bench command SCALE LAST_FRAME [low-memory] [WINDFX]
// `command` measures what a user meets (issue 23): it runs `windfx run smoke --particle-scale
// SCALE --frames 1-LAST_FRAME` (the built windfx, or WINDFX) as a child process and reports its
// peak resident memory as the kernel accounts it when the child ends (wait4's ru_maxrss, what
// `/usr/bin/time -f %M` prints) over the live particles its --json summary gives: no high-water
// mark reset, no malloc_trim, nothing in the process but the command. The phases above are for
// finding where the memory goes.
// `trim` calls malloc_trim(0) after each write, to show how much freed memory glibc's arenas keep
// resident between writes. `low-memory` runs the loop of `windfx run --low-memory` instead: each
// frame written from the simulation's own particles (Simulation::lendState), no copy, no overlap.
#include <openvdb/openvdb.h>
#include <openvdb/points/PointConversion.h>
#include <openvdb/points/PointDataGrid.h>
#include <openvdb/points/PointGroup.h>
#include <openvdb/tools/PointIndexGrid.h>
#include <tbb/global_control.h>
#include <tbb/info.h>

#include <malloc.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "bench/plume_particles.h"
#include "bench/scratch_folder.h"
#include "emitters/births.h"
#include "engine/cache/frame_writer.h"
#include "engine/cache/state_file.h"
#include "engine/run/background_writer.h"
#include "engine/run/frame_outputs.h"
#include "engine/sim/simulation.h"

namespace {

using namespace windfx;
namespace vdbp = openvdb::points;

struct Rss {
    double current = 0.0, peak = 0.0;  // bytes: VmRSS, VmHWM
};

Rss readRss()
{
    std::ifstream status("/proc/self/status");
    Rss r;
    for (std::string line; std::getline(status, line);) {
        if (line.rfind("VmRSS:", 0) == 0) r.current = 1024.0 * std::atof(line.c_str() + 6);
        if (line.rfind("VmHWM:", 0) == 0) r.peak = 1024.0 * std::atof(line.c_str() + 6);
    }
    return r;
}

// Bytes malloc has handed out and not had back, all arenas and mmapped blocks (glibc): unlike the
// RSS, not hidden by freed memory the allocator keeps for reuse.
double heapInUse()
{
    const struct mallinfo2 m = mallinfo2();
    return static_cast<double>(m.uordblks + m.hblkhd);
}

// Resets VmHWM to the current RSS (Linux ≥ 4.0), so the next reading is the peak of a phase.
void resetPeak() { std::ofstream("/proc/self/clear_refs") << "5"; }

double seconds() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

struct Phase {
    std::string name;
    Rss rss;
    double heap;  // bytes in use by malloc at the end
    std::size_t particles;
    double seconds;
};
std::vector<Phase> gPhases;

void endPhase(const std::string& name, std::size_t particles, double started)
{
    gPhases.push_back({name, readRss(), heapInUse(), particles, seconds() - started});
    const Phase& p = gPhases.back();
    std::fprintf(stderr, "%-46s %8.1f s  RSS %7.0f MiB  peak %7.0f MiB  %6.1f B/particle peak\n", name.c_str(),
                 p.seconds, p.rss.current / 1048576.0, p.rss.peak / 1048576.0,
                 p.rss.peak / static_cast<double>(particles));
    resetPeak();
}

struct ColumnBytes {
    double size = 0.0, capacity = 0.0;
};

ColumnBytes columnBytes(const ParticleSet& set)
{
    ColumnBytes b;
    set.forEachColumn([&](const auto& column) {
        using T = typename std::decay_t<decltype(column)>::value_type;
        b.size += static_cast<double>(column.size() * sizeof(T));
        b.capacity += static_cast<double>(column.capacity() * sizeof(T));
    });
    return b;
}

// OpenVDB's point-grid build step by step on one set (with gathered copies), printing the
// resident growth after each step and OpenVDB's own memUsage() of the grids.
void replicateGridBuild(const ParticleSet& set, double voxelSize)
{
    const std::size_t n = set.size();
    const auto perParticle = [n](double bytes) { return bytes / static_cast<double>(n); };
    const double base = readRss().current, heapBase = heapInUse();
    resetPeak();
    std::printf(
        "\n| grid build step (gathered, on the copy, %zu points, voxel %.4f m) | heap in use, growth "
        "B/particle | RSS growth B/particle | peak RSS growth B/particle |\n|---|---|---|---|\n",
        n, voxelSize);
    auto step = [&](const char* name) {
        const Rss r = readRss();
        std::printf("| %s | %.1f | %.1f | %.1f |\n", name, perParticle(heapInUse() - heapBase),
                    perParticle(r.current - base), perParticle(r.peak - base));
    };
    std::vector<openvdb::Vec3f> positions(n);
    for (std::size_t i = 0; i < n; ++i) positions[i] = {set.px[i], set.py[i], set.pz[i]};
    step("positions gathered (Vec3f)");
    const auto xform = openvdb::math::Transform::createLinearTransform(voxelSize);
    const vdbp::PointAttributeVector<openvdb::Vec3f> wrapper(positions);
    auto index = openvdb::tools::createPointIndexGrid<openvdb::tools::PointIndexGrid>(wrapper, *xform);
    step("+ point index grid");
    auto grid = vdbp::createPointDataGrid<vdbp::FixedPointCodec<false>, vdbp::PointDataGrid>(*index, wrapper, *xform);
    step("+ point data grid with P (fxpt16)");
    {
        std::vector<openvdb::Vec3f> v(n);
        for (std::size_t i = 0; i < n; ++i) v[i] = {set.vx[i], set.vy[i], set.vz[i]};
        vdbp::appendAttribute<openvdb::Vec3f, vdbp::NullCodec>(grid->tree(), "v");
        vdbp::populateAttribute(grid->tree(), index->tree(), "v", vdbp::PointAttributeVector<openvdb::Vec3f>(v));
        step("+ v (its gathered copy still alive)");
    }
    step("  v's gathered copy freed");
    vdbp::appendAttribute<std::int64_t, vdbp::NullCodec>(grid->tree(), "id");
    vdbp::populateAttribute(
        grid->tree(), index->tree(), "id",
        vdbp::PointAttributeVector<std::int64_t>(std::vector<std::int64_t>(set.id.begin(), set.id.end())));
    Column<float> pscale;  // the set's column, or found from the ids as the writer finds it
    if (set.keepsAppearance()) {
        pscale = set.pscale;
    } else {
        pscale.resize(n);
        for (std::size_t i = 0; i < n; ++i) pscale[i] = set.pscaleAt(i);
    }
    for (const auto& [name, column] : {std::pair{"age", &set.age}, std::pair{"life", &set.life},
                                       std::pair{"pscale", static_cast<const Column<float>*>(&pscale)}}) {
        vdbp::appendAttribute<float, vdbp::NullCodec>(grid->tree(), name);
        vdbp::populateAttribute(grid->tree(), index->tree(), name,
                                vdbp::PointAttributeVector<float>(std::vector<float>(column->begin(), column->end())));
    }
    step("+ id, age, life, pscale");
    {
        std::vector<openvdb::Vec3f> cd(n);
        for (std::size_t i = 0; i < n; ++i) {
            const Vec3f c = set.colourAt(i);
            cd[i] = {c.x, c.y, c.z};
        }
        vdbp::appendAttribute<openvdb::Vec3f, vdbp::NullCodec>(grid->tree(), "Cd");
        vdbp::populateAttribute(grid->tree(), index->tree(), "Cd", vdbp::PointAttributeVector<openvdb::Vec3f>(cd));
    }
    step("+ Cd (its copy freed)");
    {
        std::vector<short> membership(n, 1);
        for (const char* g : {"smoke", "chimney"}) {
            vdbp::appendGroup(grid->tree(), g);
            vdbp::setGroup(grid->tree(), index->tree(), membership, g);
        }
        step("+ 2 groups (membership vector alive)");
    }
    const double indexBytes = static_cast<double>(index->memUsage());
    const double gridBytes = static_cast<double>(grid->memUsage());
    index.reset();
    step("  index grid freed");
    std::printf(
        "\nOpenVDB memUsage(): point index grid %.1f B/particle, point data grid %.1f B/particle "
        "(raw attributes: P 6 + v 12 + id 8 + age, life, pscale 12 + Cd 12 + groups 1 = 51)\n",
        perParticle(indexBytes), perParticle(gridBytes));
}

}  // namespace

// The `command` mode: the peak RSS of `windfx run` itself, measured from outside.
int command(double scale, int lastFrame, bool lowMemory, const std::string& windfx)
{
    const bench::ScratchFolder folder("memory-command");
    const std::string out = (folder.path() / "smoke.####.vdb").string();
    std::vector<std::string> args{windfx,
                                  "run",
                                  "smoke",
                                  "--particle-scale",
                                  std::to_string(scale),
                                  "--frames",
                                  "1-" + std::to_string(lastFrame),
                                  "--out",
                                  out,
                                  "--json",
                                  "--quiet"};
    if (lowMemory) args.push_back("--low-memory");
    int pipeFds[2];
    if (::pipe(pipeFds) != 0) return 1;
    const double start = seconds();
    const pid_t pid = ::fork();
    if (pid == 0) {
        ::dup2(pipeFds[1], 1);
        ::close(pipeFds[0]);
        std::vector<char*> argv;
        for (std::string& a : args) argv.push_back(a.data());
        argv.push_back(nullptr);
        ::execv(argv[0], argv.data());
        std::_Exit(127);
    }
    ::close(pipeFds[1]);
    std::string json;
    char buffer[65536];
    for (ssize_t n; (n = ::read(pipeFds[0], buffer, sizeof buffer)) > 0;) json.append(buffer, std::size_t(n));
    ::close(pipeFds[0]);
    int status = 0;
    struct rusage usage {};
    ::wait4(pid, &status, 0, &usage);
    const double wall = seconds() - start;
    if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
        std::fprintf(stderr, "%s run failed (status %d)\n", windfx.c_str(), status);
        return 1;
    }
    const std::size_t at = json.find("\"live\":");
    const double live = at == std::string::npos ? 0.0 : std::atof(json.c_str() + at + 7);
    const double peak = 1024.0 * static_cast<double>(usage.ru_maxrss);
    const double target = lowMemory ? 60.0 : 80.0;
    std::printf("| command | live particles | peak RSS (ru_maxrss) | bytes per live particle | target | wall s |\n");
    std::printf("|---|---|---|---|---|---|\n");
    std::printf(
        "| `windfx run smoke --particle-scale %g --frames 1-%d%s` | %.0f | %.0f MiB | **%.1f** | ≤ %.0f | %.1f |\n",
        scale, lastFrame, lowMemory ? " --low-memory" : "", live, peak / 1048576.0, live > 0 ? peak / live : 0.0,
        target, wall);
    return 0;
}

int main(int argc, char** argv)
{
    if (argc > 1 && std::string(argv[1]) == "command") {
        if (argc < 4) {
            std::fprintf(stderr, "usage: memory_bench command SCALE LAST_FRAME [low-memory] [WINDFX]\n");
            return 2;
        }
        bool low = false;
        std::string windfx = WINDFX_BINARY;
        for (int a = 4; a < argc; ++a) {
            if (std::string(argv[a]) == "low-memory")
                low = true;
            else
                windfx = argv[a];
        }
        return command(std::atof(argv[2]), std::atoi(argv[3]), low, windfx);
    }
    const std::size_t count = argc > 1 ? static_cast<std::size_t>(std::atof(argv[1])) : 10'000'000;
    const int frames = argc > 2 ? std::atoi(argv[2]) : 3;
    const int threads = argc > 3 && std::atoi(argv[3]) > 0 ? std::atoi(argv[3]) : tbb::info::default_concurrency();
    bool trim = false, lowMemory = false;
    for (int a = 4; a < argc; ++a) {
        trim = trim || std::string(argv[a]) == "trim";
        lowMemory = lowMemory || std::string(argv[a]) == "low-memory";
    }
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
    openvdb::initialize();

    const double start = seconds();
    SceneDef scene = loadScene("smoke");
    scene.lastFrame = 1000;
    Simulation simulation(scene.simulation);
    const SceneDef& s = scene;
    endPhase("baseline (scene, OpenVDB, no particles)", count, start);

    double t0 = seconds();
    {
        SimulationState state = simulation.captureState();
        state.populations.at(0).particles = bench::plumeParticles(s, count, state.time, /*ageFraction=*/0.9);
        std::vector<CohortState>& cohorts = state.populations.at(0).cohorts;
        for (std::size_t c = 0; c < cohorts.size(); ++c) {
            // The plume split evenly; the next births get new ids.
            cohorts[c].count = cohortShare(count, static_cast<std::uint32_t>(cohorts.size()), cohorts[c].cohort);
            cohorts[c].born.at(0) = count;
        }
        simulation.restoreState(std::move(state));
    }
    const Rss setupPeak = readRss();
    endPhase("setup (filled; peak includes the fill's own copies)", simulation.particleCount(), t0);
    gPhases.back().rss.peak = setupPeak.peak;
    resetPeak();

    const bench::ScratchFolder folder("memory");
    FrameOutputs outputs;
    outputs.points = (folder.path() / "smoke.####.vdb").string();
    outputs.state = stateFilePath(outputs.points);
    outputs.groups.setNames = {"smoke"};
    outputs.groups.emitterNames = {"chimney"};
    BackgroundWriter writer;
    // Every frame saves the resume state, a run's most memory (engine/run/state_schedule.h).
    StateSchedule schedule;
    for (int f = 0; f < frames && lowMemory; ++f) {
        // `windfx run --low-memory`: each frame written from the particles themselves, lent by the
        // simulation while it waits.
        t0 = seconds();
        simulation.advanceFrame();
        endPhase("step (nothing in flight)", simulation.particleCount(), t0);
        t0 = seconds();
        SimulationState state = simulation.lendState();
        const FrameMetadata meta{simulation.frame(), state.time, s.simulation.fps, s.simulation.seed, s.name,
                                 "smoke:4",          {}};
        writer.submit(
            [&state, meta, &outputs, &s, &schedule] { writeFrameOutputs(outputs, state, meta, s, &schedule); });
        writer.wait();
        simulation.takeBackState(std::move(state));
        if (trim) malloc_trim(0);
        endPhase("write from the lent particles (--low-memory)", simulation.particleCount(), t0);
    }
    for (int f = 0; f < frames && !lowMemory; ++f) {
        t0 = seconds();
        simulation.advanceFrame();
        const bool writing = f > 0;
        writer.wait();
        if (trim) malloc_trim(0);
        endPhase(writing ? "step, frame " + std::to_string(f) + "'s write in flight" : "step (nothing in flight)",
                 simulation.particleCount(), t0);
        t0 = seconds();
        auto state = std::make_shared<SimulationState>(simulation.captureState());
        endPhase("captureState (the copy for the writer)", simulation.particleCount(), t0);
        const FrameMetadata meta{simulation.frame(), state->time, s.simulation.fps, s.simulation.seed, s.name,
                                 "smoke:4",          {}};
        writer.submit([state, meta, &outputs, &s, &schedule] {
            writeFrameOutputs(outputs, std::move(*state), meta, s, &schedule);
        });
    }
    t0 = seconds();
    writer.wait();
    if (trim) malloc_trim(0);
    endPhase("last frame's write alone (no step)", simulation.particleCount(), t0);
    writer.finish();

    const std::size_t live = simulation.particleCount();
    std::printf("%zu live smoke particles after %d frames, %d thread(s); writer busy %.1f s in all\n\n", live, frames,
                threads, writer.busySeconds());
    std::printf(
        "| phase | seconds | RSS after, MiB | peak RSS, MiB | peak B/particle | RSS after B/particle | "
        "(peak − baseline) B/particle | malloc in use after, B/particle |\n|---|---|---|---|---|---|---|---|\n");
    double runPeak = 0.0;
    const double baseline = gPhases.front().rss.current;
    for (const Phase& p : gPhases) {
        const auto n = static_cast<double>(p.particles);
        std::printf("| %s | %.1f | %.0f | %.0f | %.1f | %.1f | %.1f | %.1f |\n", p.name.c_str(), p.seconds,
                    p.rss.current / 1048576.0, p.rss.peak / 1048576.0, p.rss.peak / n, p.rss.current / n,
                    (p.rss.peak - baseline) / n, p.heap / n);
        if (p.name.rfind("setup", 0) != 0) runPeak = std::max(runPeak, p.rss.peak);
    }
    std::printf(
        "\npeak RSS of the run (setup's fill excluded): %.0f MiB = %.1f B per live particle (target ≤ 80); "
        "%.1f B above the baseline\n",
        runPeak / 1048576.0, runPeak / static_cast<double>(live), (runPeak - baseline) / static_cast<double>(live));

    // Breakdown: the live columns, a copy like the writer's, and the grid build replicated on it.
    const ParticleSet& liveSet = simulation.particles(ParticleKind::Smoke);
    const ColumnBytes liveBytes = columnBytes(liveSet);
    const SimulationState copy = simulation.captureState();
    const ColumnBytes copyBytes = columnBytes(copy.populations.at(0).particles);
    const auto perLive = [live](double b) { return b / static_cast<double>(live); };
    std::printf("\n| held | B/particle (size) | B/particle (capacity) |\n|---|---|---|\n");
    std::printf(
        "| live ParticleSet columns (px py pz vx vy vz age life pscale cr cg cb: 4 each; id 8; emitter 2) | "
        "%.1f | %.1f |\n",
        perLive(liveBytes.size), perLive(liveBytes.capacity));
    std::printf(
        "| the steps' scratch (births, start positions, death marks): lent per running cohort "
        "(engine/sim/step_scratch.h) | ~0 | ~0 |\n");
    std::printf("| smoke stage buffers | 0 (on the stack: 3 × 3 × 512 floats = 18 KiB per task) | |\n");
    std::printf("| captureState copy for the writer | %.1f | %.1f |\n", perLive(copyBytes.size),
                perLive(copyBytes.capacity));
    replicateGridBuild(copy.populations.at(0).particles, chooseVoxelSize(copy.populations.at(0).particles, s.cache));
    return 0;
}
