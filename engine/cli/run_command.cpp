// windfx run: simulate a preset and write its frames as VDB point caches.
#include <tbb/global_control.h>
#include <tbb/info.h>

#include <charconv>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>

#include "core/errors.h"
#include "engine/cli/commands.h"
#include "engine/cli/progress.h"
#include "engine/frame_path.h"
#include "engine/simulation.h"
#include "engine/vdb_cache.h"

namespace windfx::cli {

namespace {

std::int64_t parseFrameNumber(std::string_view text, const std::string& whole)
{
    std::int64_t v = 0;
    const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
    if (text.empty() || ec != std::errc() || end != text.data() + text.size()) {
        throw InputError("--frames " + whole + ": expected A-B or A, with whole frame numbers >= 1");
    }
    return v;
}

std::pair<std::int64_t, std::int64_t> parseFrameRange(const std::string& text)
{
    const std::size_t dash = text.find('-');
    std::int64_t a, b;
    if (dash == std::string::npos) {
        a = b = parseFrameNumber(text, text);
    } else {
        a = parseFrameNumber(std::string_view(text).substr(0, dash), text);
        b = parseFrameNumber(std::string_view(text).substr(dash + 1), text);
    }
    if (a < 1 || b < a || b > 1000000) {
        throw InputError("--frames " + text + ": expected A-B with 1 <= A <= B <= 1000000");
    }
    return {a, b};
}

// "smoke:4 dust:6": the substeps each kind took in the last frame.
std::string describeSteps(const Simulation& simulation)
{
    std::string text;
    for (const Population& p : simulation.populations()) {
        if (!text.empty()) text += ' ';
        text += std::string(particleKindName(p.kind)) + ":" + std::to_string(p.stepsLastFrame);
    }
    return text;
}

}  // namespace

int runCommand(const RunOptions& options)
{
    // Everything the user gave is validated before the first file is touched.
    SceneDef scene = loadScene(options.preset);
    if (options.seed) {
        if (*options.seed < 0) throw InputError("--seed " + std::to_string(*options.seed) + ": expected a seed >= 0");
        scene.seed = static_cast<std::uint64_t>(*options.seed);
    }
    if (options.particleScale) {
        if (!(*options.particleScale > 0.0 && *options.particleScale <= 1000.0))
            throw InputError("--particle-scale " + std::to_string(*options.particleScale) +
                             ": expected a number in (0, 1000]");
        scaleParticleCount(scene, *options.particleScale);
    }
    if (!options.frames.empty()) std::tie(scene.firstFrame, scene.lastFrame) = parseFrameRange(options.frames);
    if (options.threads < 0)
        throw InputError("--threads " + std::to_string(options.threads) + ": expected N >= 1 (or 0 for all cores)");
    const std::string pattern = options.out.empty() ? "cache/" + scene.name + ".####.vdb" : options.out;
    checkFramePattern(pattern);
    checkOutputDirectory(std::filesystem::path(expandFramePattern(pattern, scene.firstFrame)).parent_path());

    const int threads = options.threads > 0 ? options.threads : tbb::info::default_concurrency();
    tbb::global_control threadLimit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));

    const auto start = std::chrono::steady_clock::now();
    const std::string presetName = scene.name;
    Simulation simulation(std::move(scene));
    const SceneDef& s = simulation.scene();
    Progress progress(s.lastFrame, options.quiet);
    FrameGroups groups;
    for (const Population& p : simulation.populations()) groups.setNames.emplace_back(particleKindName(p.kind));
    for (const EmitterEntry& e : s.emitters) groups.emitterNames.push_back(e.def.name);
    std::int64_t written = 0;
    std::uint64_t totalSteps = 0;
    while (simulation.frame() < s.lastFrame) {
        simulation.advanceFrame();
        const std::int64_t f = simulation.frame();
        const std::string steps = describeSteps(simulation);
        for (const Population& p : simulation.populations()) totalSteps += static_cast<std::uint64_t>(p.stepsLastFrame);
        if (f >= s.firstFrame) {
            FrameMetadata meta{f, simulation.time(), s.fps, s.seed, presetName, steps};
            writeFrame(expandFramePattern(pattern, f), simulation.particleSets(), meta, s.cache, &groups);
            ++written;
        }
        progress.frame(f, f, simulation.particleCount(), steps);
    }
    progress.finish();
    const FrameStats stats = simulation.lastFrameStats();
    if (stats.unconvergedSolves > 0) {
        // Never silent: a solve that hit its cap moved its particle with the last iterate.
        std::fprintf(stderr,
                     "windfx: warning: %llu of %llu implicit velocity solves did not converge; raise "
                     "[dust] newton_iterations or newton_tolerance, or use smaller steps\n",
                     static_cast<unsigned long long>(stats.unconvergedSolves),
                     static_cast<unsigned long long>(stats.solves));
    }
    if (simulation.deaths().dropped > 0) {
        std::fprintf(stderr,
                     "windfx: warning: the particle cap [scene] max_particles = %llu was reached: %llu birth(s) "
                     "dropped\n",
                     static_cast<unsigned long long>(s.maxParticles),
                     static_cast<unsigned long long>(simulation.deaths().dropped));
    }
    if (simulation.deaths().nonFinite > 0) {
        std::fprintf(stderr, "windfx: warning: %llu particle(s) became non-finite and were removed, never written\n",
                     static_cast<unsigned long long>(simulation.deaths().nonFinite));
    }
    if (!options.quiet) {
        const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        std::fprintf(stderr,
                     "windfx: wrote %lld frame(s) %s .. %s (%zu particles in the last) in %.2f s on %d thread(s), "
                     "%llu steps\n",
                     static_cast<long long>(written), expandFramePattern(pattern, s.firstFrame).c_str(),
                     expandFramePattern(pattern, s.lastFrame).c_str(), simulation.particleCount(), seconds, threads,
                     static_cast<unsigned long long>(totalSteps));
    }
    return 0;
}

}  // namespace windfx::cli
