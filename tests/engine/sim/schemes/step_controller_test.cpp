#include "engine/sim/schemes/step_controller.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "core/errors.h"

namespace windfx {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

SchemeLimits symplecticEulerLimits() { return SchemeLimits{2.0, 1.0, 2.0}; }

// Every step from t0 to tFrame with constant limits.
std::vector<Step> frameSteps(StepController& c, double t0, double tFrame, const StepLimits& limits = {})
{
    std::vector<Step> steps;
    double t = t0;
    for (bool landed = false; !landed && steps.size() < 100000;) {
        steps.push_back(c.next(t, tFrame, limits));
        t = steps.back().t1, landed = steps.back().landsOnFrame;
    }
    return steps;
}

TEST(TimeStepper, TheUserCapGivesEqualStepsThatLandExactlyOnEveryFrame)
{
    StepController c({}, {}, 1.0 / (24 * 4), kInf);
    for (int f = 1; f <= 48; ++f) {
        const double t0 = (f - 1) / 24.0, t1 = f / 24.0;
        const std::vector<Step> steps = frameSteps(c, t0, t1);
        ASSERT_EQ(steps.size(), 4u) << "frame " << f;
        EXPECT_EQ(steps.front().t0, t0);
        EXPECT_EQ(steps.back().t1, t1);  // exactly, not within rounding
        for (std::size_t i = 0; i < steps.size(); ++i) {
            EXPECT_NEAR(steps[i].duration(), 1.0 / 96, 1e-15);
            if (i > 0) {
                EXPECT_EQ(steps[i].t0, steps[i - 1].t1);
            }
        }
        EXPECT_EQ(c.takeStepCount(), 4);
    }
}

TimeStepSettings notesLanding()
{
    TimeStepSettings s;
    s.landing = StepLanding::Notes;
    return s;
}

TEST(TimeStepper, TheOneAndAHalfRuleNeverLeavesATinyLastStep)
{
    // A good step of 0.3 into a frame of 1.0: 0.3, 0.3, then 0.4 remain (≤ 1.5 × 0.3): two halves of 0.2.
    StepController c(notesLanding(), {}, 0.3, kInf);
    const std::vector<Step> steps = frameSteps(c, 0.0, 1.0);
    ASSERT_EQ(steps.size(), 4u);
    EXPECT_NEAR(steps[0].duration(), 0.3, 1e-15);
    EXPECT_NEAR(steps[1].duration(), 0.3, 1e-15);
    EXPECT_NEAR(steps[2].duration(), 0.2, 1e-15);
    EXPECT_NEAR(steps[3].duration(), 0.2, 1e-15);
    EXPECT_TRUE(steps[3].landsOnFrame);
    EXPECT_EQ(steps[3].t1, 1.0);
    // For every good step, the last steps of the frame stay at least half of it.
    for (double good = 0.011; good < 1.0; good *= 1.13) {
        StepController d(notesLanding(), {}, good, kInf);
        for (const Step& s : frameSteps(d, 0.0, 1.0)) {
            EXPECT_GE(s.duration(), 0.5 * good * (1 - 1e-12)) << "good step " << good;
            EXPECT_LE(s.duration(), good * (1 + 1e-12));
        }
    }
}

TEST(TimeStepper, EvenLandingSplitsTheRestOfTheFrameIntoEqualSteps)
{
    // A good step of 0.3 into a frame of 1.0: ⌈1/0.3⌉ = 4 steps of 0.25.
    StepController c({}, {}, 0.3, kInf);
    const std::vector<Step> steps = frameSteps(c, 0.0, 1.0);
    ASSERT_EQ(steps.size(), 4u);
    for (const Step& s : steps) EXPECT_NEAR(s.duration(), 0.25, 1e-15);
    EXPECT_EQ(steps.back().t1, 1.0);
    // As many steps as the notes' rule would take or fewer, never longer than the good step, and
    // equal within a frame while the limits hold.
    for (double good = 0.011; good < 1.0; good *= 1.13) {
        StepController even({}, {}, good, kInf), notes(notesLanding(), {}, good, kInf);
        const std::vector<Step> e = frameSteps(even, 0.0, 1.0);
        EXPECT_LE(e.size(), frameSteps(notes, 0.0, 1.0).size()) << good;
        EXPECT_EQ(e.size(), static_cast<std::size_t>(std::ceil(1.0 / good - 1e-9))) << good;
        for (const Step& s : e) {
            EXPECT_LE(s.duration(), good * (1 + 1e-12));
            EXPECT_NEAR(s.duration(), e.front().duration(), 1e-14) << good;
        }
    }
}

TEST(TimeStepper, GoodStepIsSafetyTimesTheSmallestLimit)
{
    TimeStepSettings settings;
    settings.safety = 0.5, settings.cfl = 1.0;
    const StepController c(settings, symplecticEulerLimits(), 1.0, /*smallestFeature=*/0.2);
    // Drag: the monotone limit 1/D.
    EXPECT_DOUBLE_EQ(c.goodStep({100.0, 0.0, 0.0}), 0.5 * 1.0 / 100.0);
    // Spring: the stability limit 2/√K, with the spring's own safety factor.
    EXPECT_DOUBLE_EQ(c.goodStep({0.0, 400.0, 0.0}), 0.25 * 2.0 / 20.0);
    // The wind: a particle at 4 m/s crosses the 0.2 m feature in 0.05 s.
    EXPECT_DOUBLE_EQ(c.goodStep({0.0, 0.0, 4.0}), 0.5 * 0.2 / 4.0);
    // The smallest wins; the user cap is not scaled by the safety factor.
    EXPECT_DOUBLE_EQ(c.goodStep({100.0, 400.0, 4.0}), 0.005);
    EXPECT_DOUBLE_EQ(c.goodStep({0.0, 40000.0, 4.0}), 0.0025);
    EXPECT_DOUBLE_EQ(c.goodStep({}), 1.0);
    // An unconditionally monotone scheme has no drag limit.
    const StepController implicit(settings, SchemeLimits{std::nullopt, std::nullopt, std::nullopt}, 1.0, kInf);
    EXPECT_DOUBLE_EQ(implicit.goodStep({1e4, 1e4, 10.0}), 1.0);
}

TEST(TimeStepper, StepsGrowByAtMostTheRatioCap)
{
    TimeStepSettings settings = notesLanding();  // full steps: the frame's end is far
    settings.maxStepRatio = 1.5;
    StepController c(settings, symplecticEulerLimits(), 1.0, kInf);
    // Stiff for one step (K = 10⁴ → 0.25 × 2/100 s), then free: the steps recover by 1.5× each.
    Step s = c.next(0.0, 10.0, {0.0, 1e4, 0.0});
    EXPECT_NEAR(s.duration(), 0.005, 1e-15);
    double previous = s.duration();
    for (int i = 0; i < 8; ++i) {
        s = c.next(s.t1, 10.0, {});
        EXPECT_NEAR(s.duration(), std::min(1.0, 1.5 * previous), 1e-15);
        previous = s.duration();
    }
}

TEST(TimeStepper, ImpossibleFramesAreClearErrors)
{
    TimeStepSettings settings;
    settings.maxStepsPerFrame = 10;
    StepController c(settings, symplecticEulerLimits(), 1.0, kInf);
    try {
        frameSteps(c, 0.0, 1.0, {1000.0, 0.0, 0.0});
        FAIL() << "expected a RuntimeError";
    } catch (const RuntimeError& e) {
        EXPECT_NE(std::string(e.what()).find("a frame needs more than 10 steps"), std::string::npos) << e.what();
    }
    // A scheme that is never stable on springs cannot be given a spring.
    StepController never({}, SchemeLimits{0.0, 1.0, 2.0}, 1.0, kInf);
    EXPECT_THROW(never.next(0.0, 1.0, {0.0, 1.0, 0.0}), RuntimeError);
}

}  // namespace
}  // namespace windfx
