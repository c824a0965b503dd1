// Every claim of the lecture notes about the second-order schemes, measured by running the
// schemes: the expected values below are the notes' (or, for RK3/RK4, roots of their stability
// polynomials found here independently of the scheme code).
#include "engine/sim/schemes/scheme_measurement.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

namespace windfx {
namespace {

using S = SecondOrderScheme;

SchemeMeasurement measure(S scheme)
{
    SecondOrderMethod m;
    m.scheme = scheme;
    return measureScheme(m);
}

// Root of f on [lo, hi] by bisection (f(lo) and f(hi) of opposite sign).
double root(const std::function<double(double)>& f, double lo, double hi)
{
    for (int i = 0; i < 100; ++i) {
        const double mid = 0.5 * (lo + hi);
        ((f(lo) < 0) == (f(mid) < 0) ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
}

void expectLimit(std::optional<double> measured, std::optional<double> expected, const char* what, S scheme)
{
    SCOPED_TRACE(std::string(secondOrderSchemeName(scheme)) + " " + what);
    if (!expected) {
        EXPECT_FALSE(measured.has_value()) << "expected unconditional, measured " << measured.value_or(-1);
        return;
    }
    ASSERT_TRUE(measured.has_value()) << "expected " << *expected << ", measured unconditional";
    EXPECT_NEAR(*measured, *expected, 1e-6 + 1e-6 * *expected);
}

constexpr std::optional<double> kNone = std::nullopt;

TEST(SchemeClaims, ForwardEuler)
{
    const SchemeMeasurement m = measure(S::ForwardEuler);
    // Constant acceleration: bad (1st order). Position dependence: unstable. Velocity: conditional.
    EXPECT_NEAR(*m.constantAcceleration.orderX, 1.0, 0.05);
    EXPECT_TRUE(m.constantAcceleration.exactV);
    expectLimit(m.limits.springStability, 0.0, "spring", S::ForwardEuler);
    EXPECT_GT(m.springAmplitudeChangePerPeriod, 0.1);
    expectLimit(m.limits.dampingMonotone, 1.0, "monotone", S::ForwardEuler);
    expectLimit(m.limits.dampingStability, 2.0, "stable", S::ForwardEuler);
}

TEST(SchemeClaims, SymplecticEuler)
{
    const SchemeMeasurement m = measure(S::SymplecticEuler);
    // "Velocity right, position off by O(Δt)"; stable for Δt < 2/√K with no damping; monotone
    // for Δt < 1/D and stable for Δt < 2/D.
    EXPECT_NEAR(*m.constantAcceleration.orderX, 1.0, 0.05);
    EXPECT_TRUE(m.constantAcceleration.exactV);
    expectLimit(m.limits.springStability, 2.0, "spring", S::SymplecticEuler);
    EXPECT_NEAR(m.springAmplitudeChangePerPeriod, 0.0, 1e-9);
    expectLimit(m.limits.dampingMonotone, 1.0, "monotone", S::SymplecticEuler);
    expectLimit(m.limits.dampingStability, 2.0, "stable", S::SymplecticEuler);
}

TEST(SchemeClaims, StaggeredSymplecticEulerIsExactInPositionUnderConstantAcceleration)
{
    const SchemeMeasurement m = measure(S::StaggeredSymplecticEuler);
    EXPECT_TRUE(m.constantAcceleration.exactX) << m.constantAcceleration.errorX;
    EXPECT_TRUE(m.constantAcceleration.exactV);
    // "Other cases not affected", and the staggering makes the spring second order.
    expectLimit(m.limits.springStability, 2.0, "spring", S::StaggeredSymplecticEuler);
    EXPECT_NEAR(m.springAmplitudeChangePerPeriod, 0.0, 1e-9);
    EXPECT_NEAR(*m.spring.orderX, 2.0, 0.05);
    expectLimit(m.limits.dampingMonotone, 1.0, "monotone", S::StaggeredSymplecticEuler);
    expectLimit(m.limits.dampingStability, 2.0, "stable", S::StaggeredSymplecticEuler);
}

TEST(SchemeClaims, CommonExplicitIsUnstableOnTheSpringForEveryStep)
{
    const SchemeMeasurement m = measure(S::CommonExplicit);
    EXPECT_TRUE(m.constantAcceleration.exactX);
    expectLimit(m.limits.springStability, 0.0, "spring", S::CommonExplicit);
    EXPECT_GT(m.springAmplitudeChangePerPeriod, 0.05);
    expectLimit(m.limits.dampingMonotone, 1.0, "monotone", S::CommonExplicit);
    expectLimit(m.limits.dampingStability, 2.0, "stable", S::CommonExplicit);
}

TEST(SchemeClaims, RungeKuttaIsHighOrderConditionallyStableAndDampsOscillation)
{
    // Stability polynomials R(z) = Σ_{k≤p} z^k / k! on the imaginary axis and the negative reals.
    auto poly = [](int p, double re, double im) {
        double sr = 0, si = 0, tr = 1, ti = 0;  // term = z^k/k!
        for (int k = 0; k <= p; ++k) {
            sr += tr, si += ti;
            const double nr = (tr * re - ti * im) / (k + 1), ni = (tr * im + ti * re) / (k + 1);
            tr = nr, ti = ni;
        }
        return std::hypot(sr, si);
    };
    for (int p : {3, 4}) {
        const S scheme = p == 3 ? S::RK3 : S::RK4;
        const SchemeMeasurement m = measure(scheme);
        SCOPED_TRACE(secondOrderSchemeName(scheme));
        EXPECT_TRUE(m.constantAcceleration.exactX);
        EXPECT_NEAR(*m.spring.orderX, p, 0.1);
        EXPECT_NEAR(*m.dampedSpring.orderV, p, 0.1);
        const double spring = root([&](double z) { return poly(p, 0, z) - 1.0; }, 0.5, 3.5);
        expectLimit(m.limits.springStability, spring, "spring", scheme);
        EXPECT_LT(m.springAmplitudeChangePerPeriod, 0.0);  // damps the oscillation
        const double stable = root([&](double d) { return poly(p, -d, 0) - 1.0; }, 2.0, 3.0);
        expectLimit(m.limits.dampingStability, stable, "stable", scheme);
        // RK3's factor crosses zero before −1; RK4's never does, so it is monotone until unstable.
        const double monotone =
            p == 3 ? root([](double d) { return 1 - d + d * d / 2 - d * d * d / 6; }, 1.0, 2.0) : stable;
        expectLimit(m.limits.dampingMonotone, monotone, "monotone", scheme);
    }
}

TEST(SchemeClaims, BackwardEulerIsUnconditionallyMonotone)
{
    const SchemeMeasurement m = measure(S::BackwardEuler);
    EXPECT_NEAR(*m.constantAcceleration.orderX, 1.0, 0.05);  // bad: 1st order
    expectLimit(m.limits.springStability, kNone, "spring", S::BackwardEuler);
    EXPECT_LT(m.springAmplitudeChangePerPeriod, -0.1);  // stable, but damps
    expectLimit(m.limits.dampingMonotone, kNone, "monotone", S::BackwardEuler);
    expectLimit(m.limits.dampingStability, kNone, "stable", S::BackwardEuler);
    EXPECT_NEAR(*m.dampedSpring.orderX, 1.0, 0.1);
}

TEST(SchemeClaims, TrapezoidalRuleIsUndampedOnTheSpring)
{
    const SchemeMeasurement m = measure(S::Trapezoidal);
    EXPECT_TRUE(m.constantAcceleration.exactX);
    expectLimit(m.limits.springStability, kNone, "spring", S::Trapezoidal);
    EXPECT_NEAR(m.springAmplitudeChangePerPeriod, 0.0, 1e-9);
    EXPECT_NEAR(*m.spring.orderX, 2.0, 0.05);
    expectLimit(m.limits.dampingMonotone, 2.0, "monotone", S::Trapezoidal);  // "only conditionally monotone"
    expectLimit(m.limits.dampingStability, kNone, "stable", S::Trapezoidal);
}

TEST(SchemeClaims, ImplicitCompromiseIsMonotoneOnDampingAndSecondOrderOnTheSpring)
{
    const SchemeMeasurement m = measure(S::ImplicitCompromise);
    EXPECT_TRUE(m.constantAcceleration.exactX);
    EXPECT_NEAR(*m.spring.orderX, 2.0, 0.05);
    EXPECT_NEAR(*m.spring.orderV, 2.0, 0.05);
    expectLimit(m.limits.springStability, kNone, "spring", S::ImplicitCompromise);
    EXPECT_NEAR(m.springAmplitudeChangePerPeriod, 0.0, 1e-9);
    expectLimit(m.limits.dampingMonotone, kNone, "monotone", S::ImplicitCompromise);
    expectLimit(m.limits.dampingStability, kNone, "stable", S::ImplicitCompromise);
    EXPECT_NEAR(*m.dampedSpring.orderX, 1.0, 0.1);  // "only 1st order accurate" with damping
}

TEST(SchemeClaims, CentralDifferencing)
{
    const SchemeMeasurement m = measure(S::CentralDifferencing);
    EXPECT_TRUE(m.constantAcceleration.exactX);
    expectLimit(m.limits.springStability, 2.0, "spring", S::CentralDifferencing);  // conditionally stable
    EXPECT_NEAR(m.springAmplitudeChangePerPeriod, 0.0, 1e-9);                      // no damping
    expectLimit(m.limits.dampingMonotone, 2.0, "monotone", S::CentralDifferencing);
    expectLimit(m.limits.dampingStability, kNone, "stable", S::CentralDifferencing);
    EXPECT_NEAR(*m.dampedSpring.orderX, 2.0, 0.05);
}

TEST(SchemeClaims, StaggeredImplicitExplicit)
{
    const SchemeMeasurement m = measure(S::StaggeredImplicitExplicit);
    EXPECT_TRUE(m.constantAcceleration.exactX);
    expectLimit(m.limits.springStability, 2.0, "spring", S::StaggeredImplicitExplicit);
    EXPECT_NEAR(m.springAmplitudeChangePerPeriod, 0.0, 1e-9);
    expectLimit(m.limits.dampingMonotone, kNone, "monotone", S::StaggeredImplicitExplicit);
    expectLimit(m.limits.dampingStability, kNone, "stable", S::StaggeredImplicitExplicit);
    EXPECT_NEAR(*m.dampedSpring.orderX, 1.0, 0.1);
}

TEST(SchemeClaims, NewmarkFamilyHoldsTrapezoidalAndCentralDifferencing)
{
    auto newmark = [](double beta, double gamma) {
        SecondOrderMethod m;
        m.scheme = S::Newmark;
        m.newmark = {beta, gamma};
        return measureScheme(m);
    };
    const SchemeMeasurement trapezoidal = measure(S::Trapezoidal), quarter = newmark(0.25, 0.5);
    EXPECT_EQ(trapezoidal.spring.errorX, quarter.spring.errorX);
    const SchemeMeasurement central = measure(S::CentralDifferencing), zero = newmark(0.0, 0.5);
    EXPECT_EQ(central.dampedSpring.errorV, zero.dampedSpring.errorV);
    // γ > ½ adds numerical damping and costs an order; 2β ≥ γ ≥ ½ is unconditionally stable.
    const SchemeMeasurement damped = newmark(0.3025, 0.6);
    EXPECT_LT(damped.springAmplitudeChangePerPeriod, -1e-4);
    EXPECT_NEAR(*damped.spring.orderV, 1.0, 0.1);
    expectLimit(damped.limits.springStability, kNone, "spring", S::Newmark);
    // Newmark with γ = ½ is stable on the spring for Δt√K < 1/√(¼ − β) when β < ¼.
    expectLimit(newmark(0.1, 0.5).limits.springStability, 1.0 / std::sqrt(0.25 - 0.1), "spring", S::Newmark);
    // Its damping factor is (1 − (1−γ)d)/(1 + γd): monotone for d ≤ 1/(1−γ).
    expectLimit(newmark(0.25, 0.75).limits.dampingMonotone, 4.0, "monotone", S::Newmark);
}

}  // namespace
}  // namespace windfx
