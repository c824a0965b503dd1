// The second-order schemes over long runs and real step sequences, through the same chunk code
// the particle kinds use.
#include "engine/sim/schemes/second_order_step.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "engine/sim/schemes/measurement_problems.h"
#include "engine/sim/schemes/scheme_measurement.h"
#include "engine/sim/schemes/step_controller.h"

namespace windfx {
namespace {

using S = SecondOrderScheme;

SecondOrderMethod method(S scheme)
{
    SecondOrderMethod m;
    m.scheme = scheme;
    return m;
}

const NewtonSettings kNewton{1e-13, 20};

// One frame from t0 through the given steps, closed by the staggered half kick.
void runFrame(const SecondOrderMethod& m, const LinearTestEquation& eq, SingleParticle& p, double t0,
              const std::vector<double>& steps)
{
    SolveCounts counts;
    double t = t0;
    for (double h : steps) {
        StepSpan<double> span;
        span.time = t, span.duration = h;
        stepMotion<double>(m, eq, p.chunk(), span, kNewton, counts);
        t += h;
    }
    finishStaggeredMotion<double>(m, eq, p.chunk(), t, kNewton, counts);
    ASSERT_EQ(counts.unconverged, 0u);
}

double energy(const SingleParticle& p, double K) { return 0.5 * (p.v[0] * p.v[0] + K * p.x[0] * p.x[0]); }

TEST(SecondOrderStep, EnergyOfAnUndampedSpringStaysBoundedOverAThousandPeriodsForTheSymplecticSchemes)
{
    const LinearTestEquation spring{{}, 1.0, 0.0};
    const int stepsPerPeriod = 63, periods = 1000;  // Δt√K ≈ 0.1
    const double h = 2 * std::numbers::pi / stepsPerPeriod;
    for (S scheme : {S::SymplecticEuler, S::StaggeredSymplecticEuler, S::CentralDifferencing,
                     S::StaggeredImplicitExplicit, S::Trapezoidal, S::ImplicitCompromise}) {
        SingleParticle p;
        p.x[0] = 1.0;
        double lowest = 1.0, highest = 1.0;
        // One period per frame: the staggered schemes synchronise a thousand times.
        for (int k = 0; k < periods; ++k) {
            runFrame(method(scheme), spring, p, k * stepsPerPeriod * h, std::vector<double>(stepsPerPeriod, h));
            const double e = energy(p, 1.0) / 0.5;
            lowest = std::min(lowest, e), highest = std::max(highest, e);
        }
        SCOPED_TRACE(secondOrderSchemeName(scheme));
        // Bounded: within O(Δt√K) of the start after 63 000 steps, with no drift.
        EXPECT_GT(lowest, 1.0 - 0.1);
        EXPECT_LT(highest, 1.0 + 0.1);
    }
    // The others do drift: forward Euler gains energy, backward Euler and RK4 lose it.
    auto finalEnergy = [&](S scheme) {
        SingleParticle p;
        p.x[0] = 1.0;
        for (int k = 0; k < periods; ++k)
            runFrame(method(scheme), spring, p, 0.0, std::vector<double>(stepsPerPeriod, h));
        return energy(p, 1.0) / 0.5;
    };
    EXPECT_GT(finalEnergy(S::ForwardEuler), 1e10);
    EXPECT_LT(finalEnergy(S::BackwardEuler), 1e-10);
    const double rk4 = finalEnergy(S::RK4);
    EXPECT_LT(rk4, 1.0 - 1e-6);
    EXPECT_GT(rk4, 0.99);
}

TEST(SecondOrderStep, SymplecticEulerIsStableJustBelowTwoOverRootKAndGrowsJustAbove)
{
    const LinearTestEquation spring{{}, 4.0, 0.0};  // 2/√K = 1 s
    auto largest = [&](double h) {
        SingleParticle p;
        p.x[0] = 1.0;
        runFrame(method(S::SymplecticEuler), spring, p, 0.0, std::vector<double>(20000, h));
        return std::isfinite(p.x[0]) ? std::abs(p.x[0]) : HUGE_VAL;
    };
    EXPECT_LT(largest(0.99), 10.0);
    EXPECT_GT(largest(1.01), 1e6);
}

// x at the end of a frame of `duration` split by `steps` (scaled to sum to the duration).
double frameResult(S scheme, const LinearTestEquation& eq, std::vector<double> steps, double duration)
{
    double sum = 0;
    for (double s : steps) sum += s;
    for (double& s : steps) s *= duration / sum;
    SingleParticle p;
    p.x[0] = 1.0, p.v[0] = 0.5;
    runFrame(method(scheme), eq, p, 0.0, steps);
    return p.x[0];
}

// The step sequences a frame can be split into: even, the controller's with the notes' 1.5·Δt
// rule's uneven ending, growing, and irregular. `n` sets the scale: halving every step doubles n.
std::vector<std::vector<double>> stepSequences(int n, double duration)
{
    std::vector<std::vector<double>> all;
    all.push_back(std::vector<double>(n, 1.0));
    TimeStepSettings notes;
    notes.landing = StepLanding::Notes;
    StepController controller(notes, {}, duration / (n - 0.4), std::numeric_limits<double>::infinity());
    std::vector<double> controlled;
    for (double t = 0;;) {
        const Step s = controller.next(t, duration, {});
        controlled.push_back(s.duration());
        t = s.t1;
        if (s.landsOnFrame) break;
    }
    EXPECT_LT(controlled.back(), controlled.front());  // the sequence really is uneven
    all.push_back(controlled);
    std::vector<double> growing, irregular;
    for (int i = 0; i < n; ++i) growing.push_back(1.0 + 2.0 * i / n);
    for (int i = 0; i < n; ++i) irregular.push_back(1.0 + 0.6 * std::sin(7.3 * i));
    all.push_back(growing);
    all.push_back(irregular);
    return all;
}

TEST(SecondOrderStep, StaggeredFramesAgreeToTheirOrderWhateverTheSubstepSequence)
{
    const double duration = 0.5;
    // Gravity and a spring: second order for both staggered schemes. Adding damping: first order.
    const LinearTestEquation spring{{0, 0, -9.81}, 30.0, 0.0}, damped{{0, 0, -9.81}, 30.0, 3.0};
    for (S scheme : {S::StaggeredSymplecticEuler, S::StaggeredImplicitExplicit}) {
        for (const auto& [eq, order] : {std::pair{spring, 2.0}, std::pair{damped, 1.0}}) {
            const double exact = frameResult(S::RK4, eq, std::vector<double>(20000, 1.0), duration);
            // Fine enough that the leading error term dominates every sequence's.
            const auto coarse = stepSequences(128, duration), fine = stepSequences(256, duration);
            for (std::size_t k = 0; k < coarse.size(); ++k) {
                const double e1 = std::abs(frameResult(scheme, eq, coarse[k], duration) - exact);
                const double e2 = std::abs(frameResult(scheme, eq, fine[k], duration) - exact);
                SCOPED_TRACE(std::string(secondOrderSchemeName(scheme)) + " sequence " + std::to_string(k) +
                             (eq.D > 0 ? " damped" : ""));
                EXPECT_NEAR(std::log2(e1 / e2), order, 0.35);
                // Every sequence's error is of the size of the even split's: they agree to their order.
                const double even = std::abs(frameResult(scheme, eq, coarse[0], duration) - exact);
                EXPECT_LT(e1, 6.0 * even + 1e-12);
            }
        }
    }
}

}  // namespace
}  // namespace windfx

namespace windfx {
namespace {

// The finding of bench/step_sequence_stability.cpp that chose the default landing: the notes'
// 1.5·Δt rule repeats one uneven step pattern every frame, which pumps a spring whose half-period
// is near a whole number of frames; the even landing keeps every spring bounded. The spring's
// constant-step limit 2/√K is `limitInFrames` frames.
double energyGrowth(StepLanding landing, double springSafety, double limitInFrames, int frames)
{
    const double fps = 24.0;
    const double rootK = 2.0 / (limitInFrames / fps);
    const LinearTestEquation spring{{}, rootK * rootK, 0.0};
    const SecondOrderMethod m = method(S::StaggeredSymplecticEuler);
    TimeStepSettings settings;
    settings.landing = landing, settings.springSafety = springSafety;
    StepController controller(settings, measureLimits(m), 1.0, std::numeric_limits<double>::infinity());
    SingleParticle p;
    p.x[0] = 1.0;
    const double start = energy(p, spring.K);
    for (int f = 0; f < frames; ++f) {
        std::vector<double> steps;
        for (double t = f / fps;;) {
            const Step s = controller.next(t, (f + 1) / fps, StepLimits{0.0, spring.K, 0.0});
            steps.push_back(s.duration());
            t = s.t1;
            if (s.landsOnFrame) break;
        }
        runFrame(m, spring, p, f / fps, steps);
    }
    return energy(p, spring.K) / start;
}

TEST(SecondOrderStep, EvenLandingKeepsSpringsStableWhereTheNotesLandingPumpsThem)
{
    double notes = 0, even = 0, evenDefault = 0;
    for (double frames = 0.05; frames < 3.0; frames *= 1.02) {
        notes = std::max(notes, energyGrowth(StepLanding::Notes, 0.5, frames, 200));
        even = std::max(even, energyGrowth(StepLanding::Even, 0.5, frames, 200));
        evenDefault =
            std::max(evenDefault, energyGrowth(StepLanding::Even, TimeStepSettings{}.springSafety, frames, 200));
    }
    EXPECT_GT(notes, 1e3);
    EXPECT_LT(even, 4.0);
    EXPECT_LT(evenDefault, 4.0);
}

}  // namespace
}  // namespace windfx
