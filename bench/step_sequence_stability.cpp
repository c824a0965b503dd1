// step_sequence_stability: the spring's stability limit under the step sequences the simulation
// really takes, from which time_step.landing, spring_safety and max_step_ratio are chosen.
//
// Varying steps can go unstable below the constant-step limit (J. P. Wright, JCP 1998; Skeel 1993
// for leapfrog). Particles in double precision go through exactly the loop of Simulation::advance:
// per frame {limits → StepController::next → stepMotion} until the step lands on the frame, then
// finishStaggeredMotion; 24 fps, the user cap 1 s so that only the spring binds. For each scheme
// with a finite spring limit z = Δt·√K (measureLimits), s* is the largest safety at which the
// energy stays below B × the initial over N = 2000 frames (B = 100 unless given) for every
// stiffness of a sweep whose constant-step limit z/√K spans 0.05 to 3 frame durations
// (log-spaced), for max_step_ratio 1.25, 1.5, 2 and 10 with the notes' landing (the 1.5·Δt rule),
// and for the default even landing:
//
//   1. linear spring a = −Kx, 2000 stiffnesses. A constant K makes the same steps every frame (with
//      the notes' landing: the landing step or the two halves of the 1.5·Δt rule, the ratio cap's
//      ramp after them; with the even landing: equal steps), so the
//      motion is linear and frame-periodic: its growth per frame is the spectral radius of the
//      frame map, measured by running two particles, (x, v) = (1, 0) and (0, 1), through frames
//      7–10 of the loop. Bounded over N frames in the worst phase is growth ≤ B^(1/2N) per frame.
//      Also: the worst stiffness's e-folding time at a few safeties.
//   2. hardening spring a = −K₀x(1 + |x|²/L²) from rest at x = √3·L, 50 stiffnesses (z/√K at the
//      stiffest point): the local stiffness K₀(1 + 3x²/L²), given to the controller before every
//      step, varies ×10 over an oscillation, so Δt changes every step. One particle; the energy
//      ½v² + K₀(½x² + ¼x⁴/L²) is checked at every frame time. Also: how many stiffnesses are
//      unbounded at a few safeties.
//   3. for contrast, no controller: steps alternating h = s·z/√K and h/r. The largest s with every
//      s' ≤ s stable (spectral radius of the measured two-step map ≤ 1 + 10⁻⁹): the Wright/Skeel
//      effect on its own.
//
// The last column of 1 and 2, "equal steps", is the engine's default landing (time_step.landing =
// "even"): the remaining time of the frame in ⌈remaining/Δt⌉ equal steps; the others use
// landing = "notes". Here the safety factor is the spring's (time_step.spring_safety).
//
// s* is bisected in log s on [0.02, 1.2] against the worst case over all stiffnesses (a single
// stiffness can be unstable at some s and stable at a larger one), to 2 %.
//
// Built with the benchmarks (not run by CI); about a minute on two cores:
//   ./build/bench/step_sequence_stability [B]
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "core/errors.h"
#include "engine/sim/frame_clock.h"
#include "engine/sim/schemes/scheme_measurement.h"
#include "engine/sim/schemes/second_order_step.h"
#include "engine/sim/schemes/step_controller.h"

namespace {

using namespace windfx;

constexpr double kFps = 24.0;
constexpr int kFrames = 2000;     // N
constexpr double kUserCap = 1.0;  // s: far above every spring step, so that only the spring binds
// The sweeps' constant-step limit z/√K over the frame duration.
constexpr double kFewestFrames = 0.05, kMostFrames = 3.0;
constexpr int kLinearStiffnesses = 2000;
constexpr int kHardeningStiffnesses = 50;
constexpr int kSettleFrames = 6, kMapFrames = 4;  // the frame map: frames 7–10
constexpr double kSmallestSafety = 0.02, kLargestSafety = 1.2;
constexpr int kBisections = 8;             // in log s: (1.2 / 0.02)^(1/256), s* to 2 %
constexpr double kRunaway = 1e6;           // × the bound at any step: unbounded without finishing the frame
constexpr double kGrowthTolerance = 1e-9;  // as in scheme_measurement.cpp
constexpr double kRatios[] = {1.25, 1.5, 2.0, 10.0};
constexpr std::size_t kShownColumn = 1;  // the ratio of the equal-steps column and of the profiles
constexpr double kShownRatio = kRatios[kShownColumn];
constexpr double kShownSafeties[] = {0.1, 0.2, 0.3, 0.5, 0.7};
constexpr double kAlternations[] = {1.5, 2.0, 4.0};

const SecondOrderScheme kSchemes[] = {
    SecondOrderScheme::SymplecticEuler,
    SecondOrderScheme::StaggeredSymplecticEuler,
    SecondOrderScheme::CentralDifferencing,
    SecondOrderScheme::StaggeredImplicitExplicit,
    SecondOrderScheme::RK3,
    SecondOrderScheme::RK4,
};
constexpr std::size_t kSchemeCount = std::size(kSchemes);
constexpr std::size_t kColumns = std::size(kRatios) + 1;  // every ratio, then equal steps

NewtonSettings newton() { return {1e-13, 20}; }

/// a = −K₀ x (1 + |x|²/L²): a linear spring for invL2 = 0, hardening otherwise.
struct Spring {
    bool linearInVelocity() const { return true; }
    double K0 = 1.0;     // 1/s²
    double invL2 = 0.0;  // 1/L², 1/m²

    /// ∂a/∂x along the motion (the x axis): what the controller is told.
    double stiffness(double x) const { return K0 * (1.0 + 3.0 * invL2 * x * x); }
    double energy(double x, double v) const { return 0.5 * v * v + K0 * x * x * (0.5 + 0.25 * invL2 * x * x); }

    template <class T>
    void accelerate(double, std::size_t, Vec3Span<const T> x, Vec3Span<const T>, Vec3Span<T> a,
                    AccelerationJacobians<T> jacobians) const
    {
        for (std::size_t i = 0; i < x.size; ++i) {
            const T p[3] = {x.x[i], x.y[i], x.z[i]};
            const T g = T(1) + T(invL2) * (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
            a.x[i] = -T(K0) * g * p[0], a.y[i] = -T(K0) * g * p[1], a.z[i] = -T(K0) * g * p[2];
            for (int r = 0; r < 3; ++r) {
                for (int c = 0; c < 3; ++c) {
                    const T diagonal = r == c ? g : T(0);
                    if (jacobians.position) {
                        jacobians.position[3 * r + c][i] = -T(K0) * (diagonal + T(2 * invL2) * p[r] * p[c]);
                    }
                    if (jacobians.velocity) jacobians.velocity[3 * r + c][i] = T(0);
                }
            }
        }
    }
};
static_assert(AccelerationModel<Spring, double>);

/// Up to two particles in double precision, moving along the x axis.
struct Particles {
    double x[3][2] = {}, v[3][2] = {}, drift[2] = {};
    std::size_t size = 1;
    MotionChunk<double> chunk() { return {{x[0], x[1], x[2], size}, {v[0], v[1], v[2], size}, drift, 0}; }
};

/// The engine's StepController with the notes' landing (full steps, then two halves when
/// t + 1.5Δt reaches the frame) or, with equalSteps, the default even landing (the rest of the
/// frame in ⌈remaining/Δt⌉ equal steps). `safety` is the spring's safety factor.
class Stepper {
public:
    Stepper(const SchemeLimits& limits, double safety, double maxStepRatio, bool equalSteps)
        : mController(settings(safety, maxStepRatio, equalSteps), limits, kUserCap,
                      std::numeric_limits<double>::infinity())
    {
    }

    Step next(double t, double tFrame, const StepLimits& limits) { return mController.next(t, tFrame, limits); }
    void endFrame() { mController.takeStepCount(); }

private:
    static TimeStepSettings settings(double safety, double maxStepRatio, bool equalSteps)
    {
        TimeStepSettings s;
        s.springSafety = safety, s.maxStepRatio = maxStepRatio;
        s.landing = equalSteps ? StepLanding::Even : StepLanding::Notes;
        return s;
    }

    StepController mController;
};

/// A run: the scheme, the spring and how the steps are chosen.
struct Case {
    SecondOrderMethod method;
    SchemeLimits limits;
    Spring spring;
    double maxStepRatio = 1.5;
    bool equalSteps = false;
};

/// Frames [first, first + count) of the simulation's loop (Simulation::advance), every particle on
/// the same steps. stepDone(p) after every step and frameDone(p) at every frame time may stop the
/// run by returning false.
template <class StepDone, class FrameDone>
bool runFrames(const Case& c, Stepper& stepper, Particles& p, int first, int count, StepDone stepDone,
               FrameDone frameDone)
{
    const FrameClock clock(kFps, 1);
    SolveCounts counts;
    for (int frame = first; frame < first + count; ++frame) {
        const double tFrame = clock.frameTime(frame + 1);
        double t = clock.frameTime(frame);
        for (bool landed = false; !landed;) {
            StepLimits limits;
            for (std::size_t i = 0; i < p.size; ++i) {
                limits.stiffness = std::max(limits.stiffness, c.spring.stiffness(p.x[0][i]));
            }
            const Step step = stepper.next(t, tFrame, limits);
            StepSpan<double> span;
            span.time = step.t0, span.duration = step.duration();
            stepMotion<double>(c.method, c.spring, p.chunk(), span, newton(), counts);
            t = step.t1, landed = step.landsOnFrame;
            if (!stepDone(p)) return false;
        }
        finishStaggeredMotion<double>(c.method, c.spring, p.chunk(), tFrame, newton(), counts);
        stepper.endFrame();
        if (!frameDone(p)) return false;
    }
    return true;
}

double spectralRadius(double a, double b, double c, double d)
{
    const double half = 0.5 * (a + d), det = a * d - b * c, disc = half * half - det;
    if (disc >= 0) return std::max(std::abs(half + std::sqrt(disc)), std::abs(half - std::sqrt(disc)));
    return std::sqrt(std::abs(det));
}

/// A linear spring's amplitude growth per frame: the spectral radius of the map of frames 7–10, per
/// frame; infinity when a frame needs more steps than the controller allows.
double growthPerFrame(const Case& c, double safety)
try {
    Stepper stepper(c.limits, safety, c.maxStepRatio, c.equalSteps);
    Particles p;
    p.size = 2;
    auto any = [](const Particles&) { return true; };
    runFrames(c, stepper, p, 0, kSettleFrames, any, any);
    p.x[0][0] = 1.0, p.v[0][0] = 0.0, p.x[0][1] = 0.0, p.v[0][1] = 1.0;
    runFrames(c, stepper, p, kSettleFrames, kMapFrames, any, any);
    const double rho = spectralRadius(p.x[0][0], p.x[0][1], p.v[0][0], p.v[0][1]);
    return std::isfinite(rho) ? std::pow(rho, 1.0 / kMapFrames) : std::numeric_limits<double>::infinity();
} catch (const RuntimeError&) {
    return std::numeric_limits<double>::infinity();
}

/// One particle from rest at x0 over N frames: false when the energy at a frame time passes the
/// bound, or a frame needs more steps than the controller allows (a runaway hardening spring).
bool staysBounded(const Case& c, double x0, double safety, double bound)
try {
    Stepper stepper(c.limits, safety, c.maxStepRatio, c.equalSteps);
    Particles p;
    p.x[0][0] = x0;
    const double limit = bound * c.spring.energy(x0, 0.0);
    auto energy = [&](const Particles& q) { return c.spring.energy(q.x[0][0], q.v[0][0]); };
    // Mid-frame a staggered v is half a kick off: a factor of a few in energy, never kRunaway.
    return runFrames(
        c, stepper, p, 0, kFrames, [&](const Particles& q) { return energy(q) <= kRunaway * limit; },
        [&](const Particles& q) { return energy(q) <= limit; });
} catch (const RuntimeError&) {
    return false;
}

/// The constant-step limit / frame duration of stiffness k of a sweep.
double framesAt(int k, int stiffnesses)
{
    return kFewestFrames * std::pow(kMostFrames / kFewestFrames, double(k) / (stiffnesses - 1));
}

/// A spring whose constant-step limit z/√K is `frames` frame durations at its stiffest point.
Spring springFor(const SchemeLimits& limits, double frames, bool hardening)
{
    const double rootK = *limits.springStability * kFps / frames;
    return hardening ? Spring{rootK * rootK / 10.0, 1.0} : Spring{rootK * rootK, 0.0};
}

struct Worst {
    double safety = kLargestSafety;  // s*; kLargestSafety: no failure, 0: failing at kSmallestSafety
    double framesAtLimit = 0.0;      // the stiffness that failed just above s*, as z/√K in frames
};

/// s* for ok(k, s), "stiffness k is bounded at safety s", over `stiffnesses`. The stiffness that
/// failed last is tried first.
Worst largestSafeSafety(int stiffnesses, const std::function<bool(int, double)>& ok)
{
    std::vector<int> order(stiffnesses);
    for (int k = 0; k < stiffnesses; ++k) order[k] = k;
    int failed = -1;
    auto allOk = [&](double safety) {
        for (auto it = order.begin(); it != order.end(); ++it) {
            if (!ok(*it, safety)) {
                failed = *it;
                std::rotate(order.begin(), it, it + 1);
                return false;
            }
        }
        return true;
    };
    if (allOk(kLargestSafety)) return {};
    if (!allOk(kSmallestSafety)) return {0.0, framesAt(failed, stiffnesses)};
    double lo = kSmallestSafety, hi = kLargestSafety;
    int worst = failed;
    for (int i = 0; i < kBisections; ++i) {
        const double mid = std::sqrt(lo * hi);
        if (allOk(mid)) {
            lo = mid;
        } else {
            hi = mid, worst = failed;
        }
    }
    return {lo, framesAt(worst, stiffnesses)};
}

/// Runs job(i) for i < count on all hardware threads.
void parallelFor(std::size_t count, const std::function<void(std::size_t)>& job)
{
    std::atomic<std::size_t> next{0};
    std::vector<std::thread> threads;
    const unsigned n = std::max(1u, std::thread::hardware_concurrency());
    for (unsigned k = 0; k < n; ++k) {
        threads.emplace_back([&] {
            for (std::size_t i; (i = next++) < count;) job(i);
        });
    }
    for (std::thread& t : threads) t.join();
}

/// The sweep of one part: its stiffness count, whether the spring hardens, and what "bounded" is.
struct Part {
    int stiffnesses;
    bool hardening;
    std::function<bool(const Case&, double safety)> bounded;
};

Case caseFor(std::size_t scheme, const std::vector<SchemeLimits>& limits, std::size_t column, const Part& part, int k)
{
    const bool equalSteps = column == std::size(kRatios);
    return {SecondOrderMethod{kSchemes[scheme], {}}, limits[scheme],
            springFor(limits[scheme], framesAt(k, part.stiffnesses), part.hardening),
            equalSteps ? kShownRatio : kRatios[column], equalSteps};
}

/// s* for every scheme × column, index scheme · kColumns + column.
std::vector<Worst> sweep(const std::vector<SchemeLimits>& limits, const Part& part)
{
    std::vector<Worst> worst(kSchemeCount * kColumns);
    parallelFor(worst.size(), [&](std::size_t i) {
        worst[i] = largestSafeSafety(part.stiffnesses, [&](int k, double safety) {
            return part.bounded(caseFor(i / kColumns, limits, i % kColumns, part, k), safety);
        });
    });
    return worst;
}

/// profile(scheme, safety) at kShownSafeties, index scheme · kShownSafeties + safety.
std::vector<double> profile(const std::function<double(std::size_t scheme, double safety)>& value)
{
    const std::size_t n = std::size(kShownSafeties);
    std::vector<double> values(kSchemeCount * n);
    parallelFor(values.size(), [&](std::size_t i) { values[i] = value(i / n, kShownSafeties[i % n]); });
    return values;
}

std::string schemeName(std::size_t s) { return std::string(secondOrderSchemeName(kSchemes[s])); }

void printRowStart(const std::vector<SchemeLimits>& limits, std::size_t s)
{
    std::printf("%-28s %6.3f", schemeName(s).c_str(), *limits[s].springStability);
}

void printSweep(const char* title, const std::vector<SchemeLimits>& limits, const std::vector<Worst>& worst)
{
    std::printf("\n%s\n%-28s %6s", title, "scheme", "z");
    for (double r : kRatios) std::printf("  ratio %-5g     ", r);
    std::printf("  equal steps, %g\n", kShownRatio);
    for (std::size_t s = 0; s < kSchemeCount; ++s) {
        printRowStart(limits, s);
        for (std::size_t column = 0; column < kColumns; ++column) {
            const Worst& w = worst[s * kColumns + column];
            if (w.safety == 0.0) {
                std::printf("  <%4.2f  @ %5.3f  ", kSmallestSafety, w.framesAtLimit);
            } else if (w.safety == kLargestSafety) {
                std::printf("  %5.3f  (none)   ", w.safety);
            } else {
                std::printf("  %5.3f  @ %5.3f  ", w.safety, w.framesAtLimit);
            }
        }
        std::printf("\n");
    }
    std::fflush(stdout);
}

void printProfile(const std::vector<SchemeLimits>& limits, const std::vector<double>& values)
{
    std::printf("%-28s %6s", "scheme", "z");
    for (double s : kShownSafeties) std::printf("   s = %-4g", s);
    std::printf("\n");
    for (std::size_t s = 0; s < kSchemeCount; ++s) {
        printRowStart(limits, s);
        for (std::size_t j = 0; j < std::size(kShownSafeties); ++j) {
            std::printf("   %8.0f", values[s * std::size(kShownSafeties) + j]);
        }
        std::printf("\n");
    }
    std::fflush(stdout);
}

/// The largest s with every s' ≤ s stable under steps alternating h = s·z and h/r on a = −x: the
/// spectral radius of the two-step map (a staggered kick is ½(h₋ + h), h₋ the other step).
double largestAlternatingSafety(const SecondOrderMethod& method, double z, double r)
{
    auto stable = [&](double safety) {
        const double h = safety * z;
        auto apply = [&](double x, double v) {
            Particles p;
            p.x[0][0] = x, p.v[0][0] = v, p.drift[0] = h / r;
            SolveCounts counts;
            for (double duration : {h, h / r}) {
                StepSpan<double> span;
                span.duration = duration;
                stepMotion<double>(method, Spring{}, p.chunk(), span, newton(), counts);
            }
            return std::pair{p.x[0][0], p.v[0][0]};
        };
        const auto [a, c] = apply(1, 0);
        const auto [b, d] = apply(0, 1);
        return spectralRadius(a, b, c, d) <= 1.0 + kGrowthTolerance;
    };
    double lo = 0.0, hi = 0.0;
    for (int i = 1; i <= 120 && hi == 0.0; ++i) (stable(0.01 * i) ? lo : hi) = 0.01 * i;
    for (int i = 0; hi > 0.0 && i < 40; ++i) {
        const double mid = 0.5 * (lo + hi);
        (stable(mid) ? lo : hi) = mid;
    }
    return lo;
}

}  // namespace

int main(int argc, char** argv)
{
    const double bound = argc > 1 ? std::atof(argv[1]) : 100.0;
    if (argc > 2 || !(bound > 1.0)) {
        std::fprintf(stderr, "usage: %s [B: energy bound over the initial, > 1, default 100]\n", argv[0]);
        return 2;
    }
    std::vector<SchemeLimits> limits;
    for (SecondOrderScheme s : kSchemes) limits.push_back(measureLimits(SecondOrderMethod{s, {}}));
    const double tolerance = std::pow(bound, 0.5 / kFrames);  // amplitude growth per frame

    std::printf(
        "s* = the largest safety keeping the energy below %g x the initial over %d frames at %g fps for\n"
        "every stiffness; @ the stiffness that failed just above s*, as its constant-step limit z/sqrt(K) in\n"
        "frames; (none): no failure up to %g. z = the scheme's constant-step limit dt*sqrt(K).\n",
        bound, kFrames, kFps, kLargestSafety);

    const Part linear{kLinearStiffnesses, false,
                      [&](const Case& c, double safety) { return growthPerFrame(c, safety) <= tolerance; }};
    printSweep("1. linear spring a = -Kx, s* from the frame map (growth per frame <= B^(1/2N))", limits,
               sweep(limits, linear));
    std::printf("   the worst stiffness's amplitude e-folding time in frames, notes landing, ratio %g:\n", kShownRatio);
    printProfile(limits, profile([&](std::size_t s, double safety) {
                     double worst = 1.0;
                     for (int k = 0; k < linear.stiffnesses; ++k) {
                         worst = std::max(worst, growthPerFrame(caseFor(s, limits, kShownColumn, linear, k), safety));
                     }
                     return worst > 1.0 + kGrowthTolerance ? 1.0 / std::log(worst)
                                                           : std::numeric_limits<double>::infinity();
                 }));

    const Part hardening{kHardeningStiffnesses, true,
                         [&](const Case& c, double safety) { return staysBounded(c, std::sqrt(3.0), safety, bound); }};
    printSweep(
        "2. hardening spring a = -K0 x (1 + x^2) from rest at x = sqrt(3), stiffness x10; z/sqrt(K) at the stiffest",
        limits, sweep(limits, hardening));
    std::printf("   stiffnesses (of %d) unbounded, notes landing, ratio %g:\n", kHardeningStiffnesses, kShownRatio);
    printProfile(limits, profile([&](std::size_t s, double safety) {
                     int unbounded = 0;
                     for (int k = 0; k < hardening.stiffnesses; ++k) {
                         unbounded += !hardening.bounded(caseFor(s, limits, kShownColumn, hardening, k), safety);
                     }
                     return double(unbounded);
                 }));

    std::printf(
        "\n3. no controller, steps alternating h = s z/sqrt(K) and h/r: the largest s with every smaller s "
        "stable\n%-28s %6s",
        "scheme", "z");
    for (double r : kAlternations) std::printf("   r = %-4g", r);
    std::printf("\n");
    for (std::size_t s = 0; s < kSchemeCount; ++s) {
        printRowStart(limits, s);
        for (double r : kAlternations) {
            std::printf("   %8.3f",
                        largestAlternatingSafety(SecondOrderMethod{kSchemes[s], {}}, *limits[s].springStability, r));
        }
        std::printf("\n");
    }
    return 0;
}
