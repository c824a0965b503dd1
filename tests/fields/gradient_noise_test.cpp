#include "fields/gradient_noise.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>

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

// One channel of the three at q.
NoiseJet<double> channel(const double* q, std::uint32_t seed, int c)
{
    NoiseJet<double> n[3];
    gradientNoise3(q[0], q[1], q[2], seed, n);
    return n[c];
}

TEST(GradientNoise, GradientAndHessianMatchCentralDifferences)
{
    CounterRng rng(42, 0, 0);
    const double h = 1e-5;
    for (int trial = 0; trial < 2000; ++trial) {
        const double p[3] = {rng.uniform(-20, 20), rng.uniform(-20, 20), rng.uniform(-20, 20)};
        for (int c = 0; c < 3; ++c) {
            const NoiseJet<double> n = channel(p, 7u, c);
            for (int a = 0; a < 3; ++a) {
                const double dv = centralDifference([c](const double* q) { return channel(q, 7u, c).value; }, p, a, h);
                ASSERT_NEAR(n.grad[a], dv, 1e-7)
                    << "p=(" << p[0] << ", " << p[1] << ", " << p[2] << ") channel " << c << " axis " << a;
                for (int b = 0; b < 3; ++b) {
                    const int s = a == b ? a : (a + b == 1 ? 3 : (a + b == 2 ? 4 : 5));
                    const double dg =
                        centralDifference([b, c](const double* q) { return channel(q, 7u, c).grad[b]; }, p, a, h);
                    ASSERT_NEAR(n.hess[s], dg, 1e-6)
                        << "p=(" << p[0] << ", " << p[1] << ", " << p[2] << ") channel " << c << " d" << a << "d" << b;
                }
            }
        }
    }
}

TEST(GradientNoise, IsTwiceContinuouslyDifferentiableAcrossCellFaces)
{
    // Just below and just above the lattice planes x = 3, y = −2 and z = 5, value, gradient and
    // Hessian agree, in every channel.
    const double e = 1e-9;
    for (int axis = 0; axis < 3; ++axis) {
        for (double u : {0.1, 0.37, 0.93}) {
            double below[3] = {u, 0.42 - u, 0.77}, above[3];
            const double plane[3] = {3.0, -2.0, 5.0};
            below[axis] = plane[axis] - e;
            std::copy(below, below + 3, above);
            above[axis] = plane[axis] + e;
            for (int c = 0; c < 3; ++c) {
                const NoiseJet<double> b = channel(below, 11u, c), a = channel(above, 11u, c);
                EXPECT_NEAR(b.value, a.value, 1e-8);
                for (int k = 0; k < 3; ++k) EXPECT_NEAR(b.grad[k], a.grad[k], 1e-7) << k;
                for (int s = 0; s < 6; ++s) EXPECT_NEAR(b.hess[s], a.hess[s], 1e-6) << s;
            }
        }
    }
}

TEST(GradientNoise, VanishesOnTheLatticeAndItsChannelsAreIndependent)
{
    const double lattice[3] = {2.0, -3.0, 5.0};
    for (int c = 0; c < 3; ++c) EXPECT_EQ(channel(lattice, 1u, c).value, 0.0);
    const double q[3] = {0.3, 0.6, 0.2};
    EXPECT_NE(channel(q, 1u, 0).value, channel(q, 2u, 0).value) << "the seed picks the pattern";
    // A non-degenerate spread of values over many cells, the same in every channel, and no
    // correlation between channels (they share the corner hash, not its bits).
    CounterRng rng(3, 0, 0);
    const int samples = 20000;
    double sum[3] = {}, sumSquares[3] = {}, cross[3] = {};
    for (int i = 0; i < samples; ++i) {
        const double p[3] = {rng.uniform(-50, 50), rng.uniform(-50, 50), rng.uniform(-50, 50)};
        NoiseJet<double> n[3];
        gradientNoise3(p[0], p[1], p[2], 5u, n);
        for (int c = 0; c < 3; ++c) {
            ASSERT_LE(std::abs(n[c].value), 1.5);
            sum[c] += n[c].value;
            sumSquares[c] += n[c].value * n[c].value;
            cross[c] += n[c].value * n[(c + 1) % 3].value;
        }
    }
    for (int c = 0; c < 3; ++c) {
        const double rms = std::sqrt(sumSquares[c] / samples);
        EXPECT_GT(rms, 0.1) << c;
        EXPECT_LT(rms, 0.6) << c;
        EXPECT_LT(std::abs(sum[c] / samples), 0.1 * rms) << "channel " << c << " has no bias";
        EXPECT_LT(std::abs(cross[c] / samples), 0.05 * rms * rms) << "channels " << c << " and " << (c + 1) % 3;
    }
}

}  // namespace
}  // namespace windfx
