// windfx: wind-driven particle effects written as OpenVDB point caches.
// Exit codes: 0 success, 1 runtime failure, 2 bad usage or bad input; every failure prints one
// line "windfx: error: …" on stderr.
#include <malloc.h>
#include <CLI/CLI.hpp>

#include <algorithm>
#include <climits>
#include <cstdio>
#include <exception>
#include <vector>

#include "core/errors.h"
#include "core/version.h"
#include "engine/cli/commands.h"
#include "engine/cli/mpi_ranks.h"

namespace {

int fail(int code, const std::string& message)
{
    const windfx::cli::MpiRanks& ranks = windfx::cli::mpiRanks();
    if (ranks.active() && ranks.size() > 1) {
        // One rank's failure ends the job: the others would wait for it at the next collective.
        std::fprintf(stderr, "windfx: error: rank %u of %u: %s\n", ranks.rank(), ranks.size(),
                     windfx::oneLine(message).c_str());
        std::fflush(stderr);
        ranks.abort(code);
    }
    std::fprintf(stderr, "windfx: error: %s\n", windfx::oneLine(message).c_str());
    return code;
}

}  // namespace

int main(int argc, char** argv)
{
    using namespace windfx::cli;
    const MpiRanks ranks(argc, argv);
    setMpiRanks(&ranks);
    CLI::App app{
        "windfx — smoke and dust carried by a divergence-free procedural wind, written as OpenVDB point caches.\n"
        "Example: windfx run smoke   (writes cache/smoke.0001.vdb ...)",
        "windfx"};
    app.set_version_flag("--version", std::string("windfx ") + windfx::kEngineVersion);
    app.require_subcommand(1);
    app.fallthrough(false);

    // --set on every command that takes a preset: one assignment per use, in order.
    auto addSetOption = [](CLI::App* command, std::vector<std::string>& sets) {
        command
            ->add_option("--set", sets,
                         "override a preset key, checked like the file's keys: --set scene.fps=30 "
                         "--set emitter[0].rate=5000 --set 'wind.uniform[0].velocity=[2, 0, 0]'; repeatable; a "
                         "value that is not TOML is a string (--set smoke.integrator=rk4); emitter[n] one past the "
                         "last adds an emitter")
            ->expected(1)
            ->allow_extra_args(false)
            ->take_all();
    };
    RunOptions run;
    CLI::App* runCmd = app.add_subcommand("run",
                                          "Simulate a preset and write one VDB point cache per frame.\n"
                                          "Example: windfx run smoke --frames 1-24 --out shots/a/smoke.####.vdb");
    runCmd->add_option("preset", run.preset, "built-in preset name (see `windfx presets`) or a .toml file")->required();
    addSetOption(runCmd, run.sets);
    runCmd->add_option("--out", run.out,
                       "output pattern; #### becomes the zero-padded frame (default cache/<preset>.####.vdb)");
    runCmd->add_option("--frames", run.frames, "frames to write, A-B or A (default: the preset's [scene] frames)");
    runCmd->add_option("--threads", run.threads, "worker threads; 0 = all cores (default 0)");
    runCmd->add_option("--seed", run.seed, "emission seed, overrides [scene] seed");
    runCmd->add_option("--particle-scale", run.particleScale,
                       "multiplies every emitter's rate and bursts (the preset's particle_scale too), e.g. 0.1 for a "
                       "quick look, 10 for a final");
    runCmd->add_option("--up", run.up,
                       "y writes y-up data (P, v, w and orient turned by -90 degrees about x) for pipelines that "
                       "expect it; z (the engine's frame) by default");
    runCmd->add_flag("--density", run.density,
                     "also write the smoke and dust of each frame as a fog volume, a FloatGrid \"density\", in "
                     "<name>_density.####.vdb beside the points (docs/EXTRA-OUTPUTS.md)");
    runCmd->add_flag("--wind", run.wind,
                     "also write the wind of each frame over the [domain] as a Vec3SGrid \"vel\", in "
                     "<name>_wind.####.vdb");
    runCmd->add_flag("--resume", run.resume,
                     "continue a killed or interrupted run from its last saved frame (saved at a stop, and during a "
                     "run as often as costs at most a tenth of its time), giving the same frames as "
                     "an uninterrupted run (starts afresh when there is nothing to resume)");
    runCmd->add_option("--mpi-frames", run.mpiFrames,
                       "under mpirun, where the frames end up: merged (default) - the ranks merge each frame's parts "
                       "into one file when all ranks are done; parts - one file per rank and frame, as --shard "
                       "writes them");
    runCmd->add_option("--shard", run.shard,
                       "R/N: simulate only shard R (0 <= R < N) of the run split N ways, writing part files "
                       "<name>.####.part-R-of-N.vdb; the N parts together hold exactly the whole run's particles "
                       "(`windfx merge` joins them; docs/SCALING.md)");
    runCmd->add_flag("--low-memory", run.lowMemory,
                     "write each frame from the simulation's own particles while it waits, instead of from a copy "
                     "while the next frame simulates, and give each frame's memory back: no second copy of the "
                     "particles (about 58 instead of 126 bytes per smoke particle at the peak, 4e6 particles), the "
                     "writing no longer hidden; the same frames");
    runCmd->add_flag("--json", run.json,
                     "print a summary on stdout at the end: frames, particles, births and deaths, steps, timings, "
                     "the files written");
    runCmd->add_flag("--quiet,-q", run.quiet, "no progress or summary on stderr");

    MergeOptions merge;
    CLI::App* mergeCmd = app.add_subcommand(
        "merge",
        "Join the part files of a run split with `run --shard R/N` into the whole run's frames: one\n"
        "file per frame whose points are, bit for bit, those of the same run in one process.\n"
        "Example: windfx merge cache/storm.####.vdb --remove-parts");
    mergeCmd->add_option("pattern", merge.pattern, "the --out pattern the shards were run with")->required();
    mergeCmd->add_option("--frames", merge.frames, "frames to merge, A-B or A (default: every frame with parts)");
    mergeCmd->add_flag("--remove-parts", merge.removeParts,
                       "delete each frame's part files once its merged frame is written");
    mergeCmd->add_flag("--json", merge.json, "one JSON object on stdout: each frame's parts, points and files");
    mergeCmd->add_flag("--quiet,-q", merge.quiet, "no line per frame on stderr");

    PresetsOptions presets;
    CLI::App* presetsCmd = app.add_subcommand("presets",
                                              "List the built-in presets, or print one as TOML.\n"
                                              "Example: windfx presets smoke > my_smoke.toml");
    presetsCmd->add_option("name", presets.name, "preset to print");

    InspectOptions inspect;
    CLI::App* inspectCmd =
        app.add_subcommand("inspect",
                           "Show the grids, points, attributes and metadata of a .vdb file, or one line per file of a\n"
                           "folder; with --check, validate a whole cache and exit 1 when it has problems.\n"
                           "Example: windfx inspect cache/smoke.0001.vdb --json\n"
                           "         windfx inspect cache --check");
    inspectCmd->add_option("path", inspect.path, "a .vdb file, or a folder of them")->required();
    inspectCmd->add_flag("--check", inspect.check,
                         "validate every frame sequence: missing frames, unreadable files, metadata, non-finite "
                         "values, ids and ages from frame to frame (docs/commands/inspect.md)");
    inspectCmd->add_flag("--json", inspect.json, "machine-readable output on stdout");

    VerifyCommandOptions verify;
    CLI::App* verifyCmd = app.add_subcommand(
        "verify",
        "Measure that a preset's wind is divergence-free and never crosses an obstacle; exit 1 on failure.\n"
        "Example: windfx verify smoke --resolution 48 --json");
    verifyCmd->add_option("preset", verify.preset, "built-in preset name or a .toml file")->required();
    addSetOption(verifyCmd, verify.sets);
    verifyCmd->add_option("--frame", verify.frame,
                          "frame whose time the wind is sampled at (default: the first frame)");
    verifyCmd->add_option("--resolution", verify.resolution,
                          "lattice points per axis over the preset's [domain] (default 32)");
    verifyCmd->add_flag("--json", verify.json, "machine-readable report on stdout");

    FieldOptions field;
    CLI::App* fieldCmd = app.add_subcommand("field",
                                            "Write a preset's wind at one frame as a Vec3SGrid named \"vel\".\n"
                                            "Example: windfx field smoke --frame 24 --out smoke_wind.vdb");
    fieldCmd->add_option("preset", field.preset, "built-in preset name or a .toml file")->required();
    addSetOption(fieldCmd, field.sets);
    fieldCmd->add_option("--frame", field.frame, "frame whose time the wind is sampled at (default 1)");
    fieldCmd->add_option("--out", field.out, "the .vdb file to write")->required();
    fieldCmd->add_option("--voxel-size", field.voxelSize,
                         "voxel size in metres (default: the domain's longest side / 64)");
    fieldCmd->add_flag("--quiet,-q", field.quiet, "no summary on stderr");

    SchemesOptions schemes;
    CLI::App* schemesCmd = app.add_subcommand(
        "schemes",
        "Run every second-order integrator on the notes' test equations (a = g, a = -Kx, a = -Dv, a damped\n"
        "spring) and print the measured orders of accuracy, stability and monotonicity limits.\n"
        "Example: windfx schemes --json");
    schemesCmd->add_flag("--json", schemes.json, "one JSON array with an object per scheme on stdout");
    schemesCmd->add_option("--newmark-beta", schemes.newmarkBeta, "beta of the newmark row (default 0.25)");
    schemesCmd->add_option("--newmark-gamma", schemes.newmarkGamma, "gamma of the newmark row (default 0.5)");

    PreviewOptions preview;
    CLI::App* previewCmd = app.add_subcommand(
        "preview",
        "Draw a quick picture of a cache frame, or of a preset simulated in memory, as an RGB PNG: smoke as\n"
        "soft splats, dust as fine grains, leaves as discs, over a ground grid with 1 m and 5 m lines.\n"
        "Example: windfx preview smoke --frame 24 --out smoke.png\n"
        "         windfx preview cache/dust.0096.vdb --view front --size 1280x720 --out dust_front.png");
    previewCmd->add_option("input", preview.input, "built-in preset name, a .toml file, or a .vdb frame")->required();
    addSetOption(previewCmd, preview.sets);
    previewCmd->add_option("--out", preview.out, "the .png file to write")->required();
    previewCmd->add_option("--frame", preview.frame, "presets only: frame to simulate up to (default: the last)");
    previewCmd->add_option("--view", preview.view,
                           "perspective (a raised three-quarter view, default), or orthographic front (along +y), "
                           "side (along -x) or top (down -z)");
    previewCmd->add_option("--size", preview.size, "picture size WxH in pixels (default 960x540)");
    previewCmd->add_flag("--quiet,-q", preview.quiet, "no progress or summary on stderr");

    if (argc < 2)
        return fail(
            2,
            "a command is required: run, merge, presets, inspect, verify, field, schemes or preview (see windfx "
            "--help)");
    const std::string first = argv[1];
    const std::vector<const CLI::App*> commands = {runCmd,    mergeCmd, presetsCmd, inspectCmd,
                                                   verifyCmd, fieldCmd, schemesCmd, previewCmd};
    if (!first.empty() && first[0] != '-' &&
        std::none_of(commands.begin(), commands.end(), [&](const CLI::App* c) { return c->get_name() == first; })) {
        std::string names;
        for (const CLI::App* c : commands) names += (names.empty() ? "" : ", ") + c->get_name();
        return fail(2, "unknown command \"" + first + "\" (commands: " + names + "; see windfx --help)");
    }
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
        return fail(2, std::string(e.what()) + " (see windfx --help)");
    }

    try {
        if (runCmd->parsed()) return runCommand(run);
        if (mergeCmd->parsed()) return mergeCommand(merge);
        if (presetsCmd->parsed()) return presetsCommand(presets);
        if (inspectCmd->parsed()) return inspectCommand(inspect);
        if (verifyCmd->parsed()) return verifyCommand(verify);
        if (fieldCmd->parsed()) return fieldCommand(field);
        if (schemesCmd->parsed()) return schemesCommand(schemes);
        if (previewCmd->parsed()) return previewCommand(preview);
    } catch (const windfx::InputError& e) {
        return fail(2, e.what());
    } catch (const windfx::Interrupted& e) {
        return fail(e.exitCode(), e.what());
    } catch (const windfx::RuntimeError& e) {
        return fail(1, e.what());
    } catch (const std::exception& e) {
        return fail(1, e.what());
    }
    return fail(2, "no command given (see windfx --help)");
}
