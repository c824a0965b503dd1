// field_slice: draws a slice of a preset's wind as a PNG — speed in colour, streamlines with
// arrowheads, obstacles in grey. The pictures in docs/FIELDS.md are made with it:
//   windfx_field_slice PRESET [--plane xz] [--at 0] [--frame F] [--width 800] --out FILE.png
#include <CLI/CLI.hpp>
#include <cstdio>

#include "core/errors.h"
#include "engine/preview/wind_slice.h"
#include "engine/scene/scene.h"
#include "engine/sim/frame_clock.h"

int main(int argc, char** argv)
{
    std::string preset, plane = "xz", out;
    double at = 0.0;
    std::int64_t frame = 1;
    int width = 800;
    CLI::App app{"Draw a slice of a preset's wind as a PNG.", "windfx_field_slice"};
    app.add_option("preset", preset, "built-in preset name or a .toml file")->required();
    app.add_option("--plane", plane, "the two axes across the picture: xy, xz or yz (default xz)");
    app.add_option("--at", at, "position on the third axis, in metres (default 0)");
    app.add_option("--frame", frame, "frame whose time the wind is drawn at (default 1)");
    app.add_option("--width", width, "picture width in pixels (default 800)");
    app.add_option("--out", out, "the .png file to write")->required();
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        if (e.get_exit_code() == 0) return app.exit(e);
        std::fprintf(stderr, "windfx_field_slice: error: %s\n", e.what());
        return 2;
    }
    try {
        const windfx::SceneDef scene = windfx::loadScene(preset);
        windfx::WindSliceOptions o;
        if (plane.size() != 2) throw windfx::InputError("--plane " + plane + ": use xy, xz or yz");
        o.plane[0] = plane[0], o.plane[1] = plane[1];
        o.at = at, o.min = scene.simulation.domainMin, o.max = scene.simulation.domainMax, o.width = width;
        o.time = windfx::FrameClock(scene.simulation.fps, scene.simulation.substeps).frameTime(frame);
        const windfx::WindSlice slice = windfx::renderWindSlice(scene.simulation.wind, o);
        slice.image.writePng(out);
        std::fprintf(stderr,
                     "windfx_field_slice: wrote %s (%dx%d), plane %s at %g m, t = %g s, colour scale 0 .. %.2f m/s\n",
                     out.c_str(), slice.image.width(), slice.image.height(), plane.c_str(), at, o.time, slice.maxSpeed);
    } catch (const windfx::InputError& e) {
        std::fprintf(stderr, "windfx_field_slice: error: %s\n", e.what());
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "windfx_field_slice: error: %s\n", e.what());
        return 1;
    }
    return 0;
}
