#include "engine/sim/schemes/scheme_measurement.h"

#include <cmath>
#include <functional>
#include <numbers>

#include "engine/sim/schemes/measurement_problems.h"
#include "engine/sim/schemes/second_order_step.h"

namespace windfx {

namespace {

// Exactness of the accuracy runs, relative.
constexpr double kRounding = 1e-12;
// How far above 1 a growth factor may be and still count as stable: rounding in the implicit
// solves grows like (Δt√K)² · 10⁻¹⁶, so 10⁻⁹ holds to Δt√K = 10³, while forward Euler's
// growth √(1 + z²) − 1 = 5·10⁻⁷ at the smallest z tried is still seen.
constexpr double kGrowthTolerance = 1e-9;

struct State1 {
    double x = 0.0, v = 0.0;
};

NewtonSettings measurementNewton() { return {1e-13, 20}; }

// Integrates from t = 0 over `steps` equal steps of h as one frame (staggered schemes finish
// with their closing half kick).
State1 integrate(const SecondOrderMethod& method, const LinearTestEquation& eq, State1 start, int steps, double h)
{
    SingleParticle p;
    p.x[0] = start.x, p.v[0] = start.v;
    SolveCounts counts;
    for (int s = 0; s < steps; ++s) {
        StepSpan<double> span;
        span.time = s * h, span.duration = h;
        stepMotion<double>(method, eq, p.chunk(), span, measurementNewton(), counts);
    }
    finishStaggeredMotion<double>(method, eq, p.chunk(), steps * h, measurementNewton(), counts);
    return {p.x[0], p.v[0]};
}

// The map (x, v) → (x', v') of one step of h in the middle of a run: for staggered schemes the
// kick ½(h + h) followed by the drift.
struct Map2 {
    double a, b, c, d;  // [[a, b], [c, d]] acting on (x, v)
};

Map2 oneStepMap(const SecondOrderMethod& method, const LinearTestEquation& eq, double h)
{
    auto apply = [&](double x, double v) {
        SingleParticle p;
        p.x[0] = x, p.v[0] = v, p.drift = h;
        StepSpan<double> span;
        span.duration = h;
        SolveCounts counts;
        stepMotion<double>(method, eq, p.chunk(), span, measurementNewton(), counts);
        return State1{p.x[0], p.v[0]};
    };
    const State1 e1 = apply(1, 0), e2 = apply(0, 1);
    return {e1.x, e2.x, e1.v, e2.v};
}

double spectralRadius(const Map2& m)
{
    const double half = 0.5 * (m.a + m.d), det = m.a * m.d - m.b * m.c, disc = half * half - det;
    if (disc >= 0) return std::max(std::abs(half + std::sqrt(disc)), std::abs(half - std::sqrt(disc)));
    return std::sqrt(det);
}

// The largest z such that ok(z') holds for every tried z' ≤ z: a geometric scan from
// kSmallestLimitTried to kLargestLimitTried, then bisection between the last pass and the first
// failure.
std::optional<double> findLimit(const std::function<bool(double)>& ok)
{
    double last = 0.0;
    for (double z = kSmallestLimitTried; z <= kLargestLimitTried * 1.0000001; z *= 1.02) {
        if (!ok(z)) {
            if (last == 0.0) return 0.0;
            double lo = last, hi = z;
            for (int i = 0; i < 60; ++i) {
                const double mid = 0.5 * (lo + hi);
                (ok(mid) ? lo : hi) = mid;
            }
            // The growth tolerance makes the last ~9 digits meaningless: report 8.
            const double scale = std::pow(10.0, 7 - std::floor(std::log10(lo)));
            return std::round(lo * scale) / scale;
        }
        last = z;
    }
    return std::nullopt;
}

double relativeError(double value, double exact, double scale)
{
    return std::abs(value - exact) / std::max(scale, 1e-300);
}

// Errors against the exact solution at steps n, 2n, 4n over [0, T].
AccuracyMeasurement measureAccuracy(const SecondOrderMethod& method, const LinearTestEquation& eq, State1 start,
                                    double duration, const std::function<State1(double)>& exact, int n)
{
    const State1 e = exact(duration);
    const double scaleX = std::max(std::abs(e.x), std::abs(start.x)) + 1.0;
    const double scaleV = std::max(std::abs(e.v), std::abs(start.v)) + 1.0;
    double ex[3], ev[3];
    for (int k = 0; k < 3; ++k) {
        const int steps = n << k;
        const State1 s = integrate(method, eq, start, steps, duration / steps);
        ex[k] = relativeError(s.x, e.x, scaleX), ev[k] = relativeError(s.v, e.v, scaleV);
    }
    AccuracyMeasurement m;
    m.errorX = ex[2], m.errorV = ev[2];
    m.exactX = ex[0] < kRounding && ex[1] < kRounding && ex[2] < kRounding;
    m.exactV = ev[0] < kRounding && ev[1] < kRounding && ev[2] < kRounding;
    if (!m.exactX && ex[2] > 0) m.orderX = std::log2(ex[1] / ex[2]);
    if (!m.exactV && ev[2] > 0) m.orderV = std::log2(ev[1] / ev[2]);
    return m;
}

LinearTestEquation spring(double K) { return {{}, K, 0.0}; }
LinearTestEquation damping(double D) { return {{}, 0.0, D}; }

}  // namespace

SchemeLimits measureLimits(const SecondOrderMethod& method)
{
    SchemeLimits limits;
    limits.springStability = findLimit(
        [&](double z) { return spectralRadius(oneStepMap(method, spring(1.0), z)) <= 1.0 + kGrowthTolerance; });
    // With D = 1 the factor v'/v of one step is the map's velocity entry.
    limits.dampingMonotone = findLimit([&](double d) {
        const double r = oneStepMap(method, damping(1.0), d).d;
        return r >= -kGrowthTolerance && r <= 1.0 + kGrowthTolerance;
    });
    limits.dampingStability =
        findLimit([&](double d) { return std::abs(oneStepMap(method, damping(1.0), d).d) <= 1.0 + kGrowthTolerance; });
    return limits;
}

SchemeMeasurement measureScheme(const SecondOrderMethod& method)
{
    SchemeMeasurement m;
    m.method = method;

    const double g = -9.81, v0 = 2.0;
    m.constantAcceleration = measureAccuracy(
        method, LinearTestEquation{{g, 0, 0}, 0, 0}, {0.0, v0}, 1.0,
        [&](double t) {
            return State1{v0 * t + 0.5 * g * t * t, v0 + g * t};
        },
        8);
    m.spring = measureAccuracy(
        method, spring(1.0), {1.0, 0.0}, 1.0,
        [](double t) {
            return State1{std::cos(t), -std::sin(t)};
        },
        16);
    const double K = 1.0, D = 0.5, zeta = 0.5 * D, wd = std::sqrt(K - zeta * zeta);
    m.dampedSpring = measureAccuracy(
        method, LinearTestEquation{{}, K, D}, {1.0, 0.0}, 1.0,
        [&](double t) {
            const double decay = std::exp(-zeta * t);
            return State1{decay * (std::cos(wd * t) + zeta / wd * std::sin(wd * t)),
                          -K / wd * decay * std::sin(wd * t)};
        },
        16);
    m.limits = measureLimits(method);
    const int stepsPerPeriod = 64;
    const double rho = spectralRadius(oneStepMap(method, spring(1.0), 2.0 * std::numbers::pi / stepsPerPeriod));
    m.springAmplitudeChangePerPeriod = std::pow(rho, stepsPerPeriod) - 1.0;
    return m;
}

}  // namespace windfx
