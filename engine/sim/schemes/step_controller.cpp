#include "engine/sim/schemes/step_controller.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/errors.h"

namespace windfx {

StepController::StepController(const TimeStepSettings& settings, const SchemeLimits& limits, double maxStep,
                               double smallestFeature)
    : mSettings(settings), mLimits(limits), mMaxStep(maxStep), mSmallestFeature(smallestFeature)
{
}

double StepController::goodStep(const StepLimits& limits) const
{
    double dt = mMaxStep;
    const double s = mSettings.safety;
    if (limits.damping > 0.0 && mLimits.dampingMonotone) {
        // Smooth decay needs the monotone limit; a scheme never monotone falls back on stability.
        const double limit =
            *mLimits.dampingMonotone > 0.0 ? *mLimits.dampingMonotone : mLimits.dampingStability.value_or(0.0);
        if (limit > 0.0) dt = std::min(dt, s * limit / limits.damping);
    }
    if (limits.stiffness > 0.0 && mLimits.springStability) {
        if (*mLimits.springStability == 0.0) {
            throw RuntimeError(
                "the integrator is unstable on springs for every time step; choose another one "
                "(see `windfx schemes`)");
        }
        dt = std::min(dt, mSettings.springSafety * *mLimits.springStability / std::sqrt(limits.stiffness));
    }
    if (limits.speed > 0.0 && std::isfinite(mSmallestFeature)) {
        dt = std::min(dt, s * mSettings.cfl * mSmallestFeature / limits.speed);
    }
    return dt;
}

Step StepController::next(double t, double tFrame, const StepLimits& limits)
{
    double dt = goodStep(limits);
    if (mPrevious > 0.0) dt = std::min(dt, mSettings.maxStepRatio * mPrevious);
    const double remaining = tFrame - t;
    Step step{t, 0.0, false};
    // The tolerances keep rounding in t from adding a step.
    if (dt >= remaining - 1e-9 * dt) {
        step.t1 = tFrame, step.landsOnFrame = true;
    } else if (mSettings.landing == StepLanding::Even) {
        const double steps = std::ceil(remaining / dt - 1e-9);
        step.t1 = t + remaining / steps;
    } else if (t + 1.5 * dt >= tFrame) {
        step.t1 = t + 0.5 * remaining;
    } else {
        step.t1 = t + dt;
    }
    mPrevious = step.duration();
    if (++mSteps > mSettings.maxStepsPerFrame) {
        std::ostringstream os;
        os << "a frame needs more than " << mSettings.maxStepsPerFrame << " steps (Δt = " << dt << " s from drag rate "
           << limits.damping << " 1/s, stiffness " << limits.stiffness << " 1/s², speed " << limits.speed
           << " m/s); choose an implicit integrator or raise time_step.max_steps_per_frame";
        throw RuntimeError(os.str());
    }
    return step;
}

int StepController::takeStepCount()
{
    const int steps = mSteps;
    mSteps = 0;
    return steps;
}

}  // namespace windfx
