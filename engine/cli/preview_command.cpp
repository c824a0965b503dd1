// windfx preview: a quick picture of a cache frame or of a preset simulated in memory, for
// checking an effect before a render. Nothing is written but the PNG.
#include <charconv>
#include <cstdio>
#include <filesystem>

#include "core/errors.h"
#include "engine/cache/frame_writer.h"
#include "engine/cli/commands.h"
#include "engine/cli/progress.h"
#include "engine/preview/frame_points.h"
#include "engine/preview/point_preview.h"
#include "engine/preview/rgb_png.h"
#include "engine/scene/scene.h"
#include "engine/sim/simulation.h"

namespace windfx::cli {

namespace {

constexpr int kMinimumSide = 16, kMaximumSide = 8192;  // px

std::pair<int, int> parseSize(const std::string& text)
{
    const std::string expected = std::string("--size ") + text + ": expected WxH in pixels, each from " +
                                 std::to_string(kMinimumSide) + " to " + std::to_string(kMaximumSide) +
                                 " (e.g. 960x540)";
    const std::size_t x = text.find('x');
    if (x == std::string::npos) throw InputError(expected);
    int w = 0, h = 0;
    const char* begin = text.data();
    const char* end = begin + text.size();
    const auto [wEnd, wError] = std::from_chars(begin, begin + x, w);
    const auto [hEnd, hError] = std::from_chars(begin + x + 1, end, h);
    if (x == 0 || wError != std::errc() || wEnd != begin + x || hError != std::errc() || hEnd != end ||
        w < kMinimumSide || h < kMinimumSide || w > kMaximumSide || h > kMaximumSide) {
        throw InputError(expected);
    }
    return {w, h};
}

// Simulates the scene from its start up to `frame`, with the progress line `windfx run` shows.
PreviewPoints simulateTo(SimulationDef def, std::int64_t frame, bool quiet)
{
    Simulation simulation(std::move(def));
    Progress progress(frame, quiet);
    while (simulation.frame() < frame) {
        simulation.advanceFrame();
        progress.frame(simulation.frame(), simulation.frame(), simulation.particleCount(), simulation.describeSteps());
    }
    progress.finish();
    return previewPointsOf(simulation);
}

}  // namespace

int previewCommand(const PreviewOptions& options)
{
    // Everything cheap is checked before a file is read or a frame simulated.
    const std::filesystem::path out(options.out);
    if (out.extension() != ".png") throw InputError("--out " + options.out + ": the file must end in .png");
    const auto [width, height] = parseSize(options.size);
    const std::optional<PreviewView> view = parsePreviewView(options.view);
    if (!view) throw InputError("--view " + options.view + ": expected perspective, front, side or top");

    const std::filesystem::path input(options.input);
    PreviewPoints points;
    std::string what;
    if (input.extension() == ".vdb") {
        if (options.frame) throw InputError("--frame: not used with a .vdb file, which is one frame already");
        if (!options.sets.empty()) throw InputError("--set: not used with a .vdb file, only with a preset");
        points = readFramePoints(input);
        checkOutputDirectory(out.parent_path());
        what = options.input;
    } else {
        SceneDef scene = loadScene(options.input, options.sets);
        const std::int64_t frame = options.frame.value_or(scene.lastFrame);
        if (frame < scene.firstFrame || frame > scene.lastFrame) {
            throw InputError("--frame " + std::to_string(frame) + ": outside the scene's frames " +
                             std::to_string(scene.firstFrame) + "-" + std::to_string(scene.lastFrame));
        }
        checkOutputDirectory(out.parent_path());
        what = scene.name + " frame " + std::to_string(frame);
        points = simulateTo(std::move(scene.simulation), frame, options.quiet);
    }

    const PreviewCamera camera = framePreview(robustBounds(points), *view, width, height);
    writeRgbPng(out, renderPreview(points, camera));
    if (!options.quiet) {
        std::fprintf(stderr, "windfx: wrote %s (%dx%d, %s view) of %s: %zu points\n", options.out.c_str(), width,
                     height, std::string(previewViewName(*view)).c_str(), what.c_str(), points.size());
    }
    return 0;
}

}  // namespace windfx::cli
