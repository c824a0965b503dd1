#include "fields/gradient_noise.h"

#include <gtest/gtest.h>

#include <cmath>

#include "emitters/counter_rng.h"

namespace windfx {
namespace {

// Central difference of f along axis a with step h.
template <class F>
double centralDifference(F f, const double p[3], int a, double h)
{
    double plus[3] = {p[0], p[1], p[2]}, minus[3] = {p[0], p[1], p[2]};
    plus[a] += h, minus[a] -= h;
    return (f(plus) - f(minus)) / (2 * h);
}

TEST(GradientNoise, GradientAndHessianMatchCentralDifferences)
{
    CounterRng rng(42, 0, 0);
    const double h = 1e-5;
    for (int trial = 0; trial < 2000; ++trial) {
        const double p[3] = {rng.uniform(-20, 20), rng.uniform(-20, 20), rng.uniform(-20, 20)};
        const NoiseJet<double> n = gradientNoise(p[0], p[1], p[2], 7u);
        for (int a = 0; a < 3; ++a) {
            const double dv =
                centralDifference([](const double* q) { return gradientNoise(q[0], q[1], q[2], 7u).value; }, p, a, h);
            ASSERT_NEAR(n.grad[a], dv, 1e-7) << "p=(" << p[0] << ", " << p[1] << ", " << p[2] << ") axis " << a;
            for (int b = 0; b < 3; ++b) {
                const int s = a == b ? a : (a + b == 1 ? 3 : (a + b == 2 ? 4 : 5));
                const double dg = centralDifference(
                    [b](const double* q) { return gradientNoise(q[0], q[1], q[2], 7u).grad[b]; }, p, a, h);
                ASSERT_NEAR(n.hess[s], dg, 1e-6)
                    << "p=(" << p[0] << ", " << p[1] << ", " << p[2] << ") d" << a << "d" << b;
            }
        }
    }
}

TEST(GradientNoise, IsTwiceContinuouslyDifferentiableAcrossCellFaces)
{
    // Just below and just above the lattice plane x = 3, value, gradient and Hessian agree.
    for (double y : {0.1, 0.37, 0.93}) {
        const double e = 1e-9;
        const NoiseJet<double> below = gradientNoise(3.0 - e, y, 0.42, 11u);
        const NoiseJet<double> above = gradientNoise(3.0 + e, y, 0.42, 11u);
        EXPECT_NEAR(below.value, above.value, 1e-8);
        for (int a = 0; a < 3; ++a) EXPECT_NEAR(below.grad[a], above.grad[a], 1e-7) << a;
        for (int s = 0; s < 6; ++s) EXPECT_NEAR(below.hess[s], above.hess[s], 1e-6) << s;
    }
}

TEST(GradientNoise, VanishesOnTheLatticeAndDependsOnTheSeed)
{
    EXPECT_EQ(gradientNoise(2.0, -3.0, 5.0, 1u).value, 0.0);
    const double a = gradientNoise(0.3, 0.6, 0.2, 1u).value, b = gradientNoise(0.3, 0.6, 0.2, 2u).value;
    EXPECT_NE(a, b);
    // A non-degenerate spread of values over many cells.
    CounterRng rng(3, 0, 0);
    double sumSquares = 0;
    for (int i = 0; i < 4000; ++i) {
        const double v = gradientNoise(rng.uniform(-50, 50), rng.uniform(-50, 50), rng.uniform(-50, 50), 5u).value;
        ASSERT_LE(std::abs(v), 1.5);
        sumSquares += v * v;
    }
    const double rms = std::sqrt(sumSquares / 4000);
    EXPECT_GT(rms, 0.1);
    EXPECT_LT(rms, 0.6);
}

}  // namespace
}  // namespace windfx
