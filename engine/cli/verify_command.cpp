// windfx verify: measures that a preset's wind is divergence-free and respects its obstacles.
#include <cstdio>

#include "core/errors.h"
#include "engine/cli/commands.h"
#include "engine/cli/json_writer.h"
#include "engine/scene/scene.h"
#include "engine/sim/frame_clock.h"
#include "fields/verification.h"

namespace windfx::cli {

namespace {

void printText(const std::string& preset, std::int64_t frame, const VerifyOptions& o, const VerifyReport& r)
{
    std::printf(
        "verify %s at frame %lld (t = %g s): %d^3 lattice over (%g, %g, %g) .. (%g, %g, %g) m, %d points in the air\n",
        preset.c_str(), static_cast<long long>(frame), o.time, o.resolution, o.min.x, o.min.y, o.min.z, o.max.x,
        o.max.y, o.max.z, r.samples);
    std::printf("  mean |u| %.4g m/s, mean |curl u| %.4g 1/s; divergences below are |div u| / %.4g 1/s\n", r.meanSpeed,
                r.meanCurl, r.normaliser);
    std::printf("  analytic divergence    max %.3e  mean %.3e   (tolerance max <= %.0e)\n", r.analyticMax,
                r.analyticMean, r.tolerances.analyticDivergence);
    std::printf("  central differences    step %.4g m: max %.3e  mean %.3e;  step/2: mean %.3e\n", r.step, r.fdMax,
                r.fdMean, r.fdMeanHalf);
    if (r.order) {
        std::printf("  observed order         %.2f   (tolerance >= %.1f; a divergence-free field gives 2)\n", *r.order,
                    r.tolerances.minimumOrder);
    } else {
        std::printf("  observed order         exact   (the differences vanish: the wind is at most linear)\n");
    }
    if (r.worstLocalOrder) {
        std::printf(
            "  worst points' order    %.2f at (%g, %g, %g)   (the %d largest differences, step/2 to step/4; "
            "tolerance >= %.1f)\n",
            *r.worstLocalOrder, r.worstLocalAt.x, r.worstLocalAt.y, r.worstLocalAt.z, VerifyTolerances::kWorstPoints,
            r.tolerances.minimumLocalOrder);
    }
    if (r.surfaceSamples > 0) {
        std::printf("  obstacle surfaces      %d points, max |u.n| / mean |u| = %.3e   (tolerance <= %.0e)\n",
                    r.surfaceSamples, r.normalFlowMax, r.tolerances.normalFlow);
    } else {
        std::printf("  obstacle surfaces      none in the domain\n");
    }
    if (r.speedUp) {
        std::printf(
            "  obstacles' speed-up    %.3f: fastest %.4g m/s at (%g, %g, %g), %.4g m/s without them   "
            "(tolerance <= %.1f)\n",
            *r.speedUp, r.fastest, r.fastestAt.x, r.fastestAt.y, r.fastestAt.z, r.freeFastest,
            r.tolerances.maximumSpeedUp);
        std::printf("  wind inside solids     %d points, max %.3e m/s   (tolerance <= %.0e of the fastest)\n",
                    r.interiorSamples, r.interiorMax, r.tolerances.interiorWind);
    }
    std::printf("%s\n", r.passed() ? "PASS" : "FAIL");
    for (const std::string& f : r.failures) std::printf("  %s\n", f.c_str());
}

void printJson(const std::string& preset, std::int64_t frame, const VerifyOptions& o, const VerifyReport& r)
{
    JsonWriter j;
    j.beginObject().key("preset").value(preset).key("frame").value(frame).key("time").value(o.time);
    j.key("resolution")
        .value(static_cast<std::int64_t>(o.resolution))
        .key("samples")
        .value(static_cast<std::int64_t>(r.samples));
    j.key("mean_speed").value(r.meanSpeed).key("mean_curl").value(r.meanCurl).key("normaliser").value(r.normaliser);
    j.key("analytic_divergence")
        .beginObject()
        .key("max")
        .value(r.analyticMax)
        .key("mean")
        .value(r.analyticMean)
        .endObject();
    j.key("finite_difference_divergence").beginObject().key("step").value(r.step).key("max").value(r.fdMax);
    j.key("mean").value(r.fdMean).key("mean_half_step").value(r.fdMeanHalf).key("order");
    if (r.order) {
        j.value(*r.order);
    } else {
        j.value(std::numeric_limits<double>::quiet_NaN());  // written as null: exact
    }
    j.endObject();
    j.key("worst_local_order");
    if (r.worstLocalOrder) {
        j.beginObject().key("order").value(*r.worstLocalOrder).key("at").beginArray();
        j.value(r.worstLocalAt.x).value(r.worstLocalAt.y).value(r.worstLocalAt.z).endArray().endObject();
    } else {
        j.value(std::numeric_limits<double>::quiet_NaN());  // null: every difference at rounding
    }
    j.key("obstacle_surfaces").beginObject().key("samples").value(static_cast<std::int64_t>(r.surfaceSamples));
    j.key("max_normal_flow").value(r.normalFlowMax).endObject();
    if (r.speedUp) {
        j.key("obstacle_speed_up").beginObject().key("ratio").value(*r.speedUp).key("fastest").value(r.fastest);
        j.key("at").beginArray().value(r.fastestAt.x).value(r.fastestAt.y).value(r.fastestAt.z).endArray();
        j.key("fastest_without_obstacles").value(r.freeFastest).endObject();
        j.key("interior_wind").beginObject().key("samples").value(static_cast<std::int64_t>(r.interiorSamples));
        j.key("max").value(r.interiorMax).key("at").beginArray();
        j.value(r.interiorAt.x).value(r.interiorAt.y).value(r.interiorAt.z).endArray().endObject();
    }
    j.key("tolerances").beginObject().key("analytic_divergence").value(r.tolerances.analyticDivergence);
    j.key("minimum_order")
        .value(r.tolerances.minimumOrder)
        .key("minimum_local_order")
        .value(r.tolerances.minimumLocalOrder)
        .key("normal_flow")
        .value(r.tolerances.normalFlow)
        .key("maximum_speed_up")
        .value(r.tolerances.maximumSpeedUp)
        .key("interior_wind")
        .value(r.tolerances.interiorWind)
        .endObject();
    j.key("passed").value(r.passed()).key("failures").beginArray();
    for (const std::string& f : r.failures) j.value(f);
    j.endArray().endObject();
    std::printf("%s\n", j.str().c_str());
}

}  // namespace

int verifyCommand(const VerifyCommandOptions& options)
{
    const SceneDef scene = loadScene(options.preset, options.sets);
    if (options.resolution < 4 || options.resolution > 256) {
        throw InputError("--resolution " + std::to_string(options.resolution) + ": expected N in [4, 256]");
    }
    const std::int64_t frame = options.frame.value_or(scene.firstFrame);
    if (frame < 0) throw InputError("--frame " + std::to_string(frame) + ": expected a frame >= 0");
    VerifyOptions v;
    v.min = scene.simulation.domainMin, v.max = scene.simulation.domainMax;
    v.time = FrameClock(scene.simulation.fps, scene.simulation.substeps).frameTime(frame);
    v.resolution = options.resolution;
    const VerifyReport report = verifyWind(scene.simulation.wind, v);
    options.json ? printJson(scene.name, frame, v, report) : printText(scene.name, frame, v, report);
    return report.passed() ? 0 : 1;
}

}  // namespace windfx::cli
