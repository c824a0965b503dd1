#pragma once
// The notes' "Time Stepping Algorithm", per particle kind:
//
//   while not done:
//     Δt = a good step (below)
//     if t + Δt ≥ t_frame:        Δt = t_frame − t, done      (land exactly on the frame)
//     elif t + 1.5Δt ≥ t_frame:   Δt = ½(t_frame − t)          (never a tiny last step)
//     step; t += Δt
//
// That is StepLanding::Notes. The default, StepLanding::Even, lands as exactly and never leaves a
// small step either, but splits what remains of the frame into ⌈remaining / Δt⌉ equal steps: the
// notes' rule repeats the same uneven ending every frame, and that frame-periodic pattern pumps
// an oscillator whose period is near a multiple of two frames (measured by
// bench/step_sequence_stability.cpp, docs/INTEGRATORS.md).
//
// A good step is a safety fraction of the smallest physical limit of the particles as they are
// now — the scheme's measured monotone limit over D for drag, its stability limit over √K for
// springs (with its own, smaller, spring_safety: oscillators are what varying steps destabilise),
// cfl × the wind's smallest feature over the fastest particle's speed — then at most
// max_step_ratio × the previous step (varying steps can go unstable below the constant-step
// limit: J. P. Wright, JCP 1998), and at most the user's cap 1/(fps · substeps).
#include <cstdint>
#include <optional>

#include "engine/sim/schemes/acceleration_model.h"
#include "engine/sim/schemes/scheme_measurement.h"

namespace windfx {

enum class StepLanding {
    Even,   // the rest of the frame in equal steps
    Notes,  // the notes' rule: full steps, then two halves when t + 1.5Δt reaches the frame
};

struct TimeStepSettings {
    double safety = 0.5;         // × the drag and wind (CFL) limits
    double springSafety = 0.25;  // × the spring limit 2/√K (measured: docs/INTEGRATORS.md)
    double cfl = 1.0;            // a step moves the fastest particle ≤ cfl × the smallest feature
    double maxStepRatio = 1.5;   // a step is at most this × the previous one
    StepLanding landing = StepLanding::Even;
    int maxStepsPerFrame = 100000;
    // The particles are dealt into this many cohorts, each taking its own steps (cohort.h); a run
    // splits into at most this many shards.
    std::uint32_t cohorts = 64;
};

struct Step {
    double t0 = 0.0, t1 = 0.0;
    bool landsOnFrame = false;
    double duration() const { return t1 - t0; }
};

class StepController {
public:
    /// `limits` are the scheme's (measureLimits), `maxStep` the user cap in seconds,
    /// `smallestFeature` the wind's (m, +∞ for none).
    StepController(const TimeStepSettings& settings, const SchemeLimits& limits, double maxStep,
                   double smallestFeature);

    /// The step from t towards tFrame for particles with these limits. Throws RuntimeError when a
    /// frame would need more than maxStepsPerFrame steps or a spring meets a scheme that is never
    /// stable on springs.
    Step next(double t, double tFrame, const StepLimits& limits);

    /// The good step for these limits before the frame rules and the ratio cap.
    double goodStep(const StepLimits& limits) const;

    /// Steps taken since the last call (the substeps of a frame).
    int takeStepCount();

    /// The last step's length (0 before the first), which caps the next: what a resumed run
    /// must restore to choose the same steps.
    double previousStep() const { return mPrevious; }
    void resumeAfter(double previousStep) { mPrevious = previousStep, mSteps = 0; }

private:
    TimeStepSettings mSettings;
    SchemeLimits mLimits;
    double mMaxStep;
    double mSmallestFeature;
    double mPrevious = 0.0;  // 0 before the first step: no ratio cap yet
    int mSteps = 0;
};

}  // namespace windfx
