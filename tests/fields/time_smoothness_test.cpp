// Gusts, noise evolution and time windows must be smooth in time: no jumps in the wind or its
// rate of change, even across the evolving noise's slot boundaries. With a C¹ wind in t the
// second difference (u(t+δ) − 2u(t) + u(t−δ))/δ² stays bounded as δ shrinks; a kink in t would
// make it grow like 1/δ.
#include <gtest/gtest.h>

#include <cmath>

#include "field_test_support.h"

namespace windfx {
namespace {

double secondDifference(const WindField& wind, const Vec3d& x, double t, double delta)
{
    const Eigen::Vector3d a = wind.sampleAt(x, t - delta).velocity, b = wind.sampleAt(x, t).velocity,
                          c = wind.sampleAt(x, t + delta).velocity;
    return ((a - 2.0 * b + c) / (delta * delta)).norm();
}

void expectSmoothInTime(const WindField& wind, const std::vector<double>& times)
{
    for (const Vec3d& x : test::randomPoints(20, {-3, -3, 0}, {3, 3, 3})) {
        for (double t : times) {
            const double coarse = secondDifference(wind, x, t, 1e-3), fine = secondDifference(wind, x, t, 2.5e-4);
            // Bounded, and converging rather than growing as δ shrinks fourfold.
            ASSERT_LT(fine, 1e3) << "x=" << x << " t=" << t;
            ASSERT_LT(fine, 1.5 * coarse + 1.0) << "x=" << x << " t=" << t << " coarse " << coarse;
        }
    }
}

TEST(TimeSmoothness, GustsAreSmooth)
{
    const WindField wind({UniformFlow(UniformFlowDef{{2.0, 0.5, 0.0}, 0.5, 30.0, 1.0, 4})});
    // Integer multiples of the period are the 1-D noise's lattice points.
    expectSmoothInTime(wind, {0.0, 1.0, 2.0, 2.37, 5.0});
    // And the gusts really vary.
    EXPECT_GT((wind.sampleAt({0, 0, 0}, 0.3).velocity - wind.sampleAt({0, 0, 0}, 0.8).velocity).norm(), 0.05);
}

TEST(TimeSmoothness, EvolvingNoiseIsSmoothAcrossItsSlots)
{
    CurlNoiseDef d;
    d.evolution = 0.5;
    d.drift = {1.0, 0.0, 0.0};
    const WindField wind({CurlNoise(d)});
    expectSmoothInTime(wind, {0.5, 1.0, 1.5, 1.23});
    // After several slots the pattern is a different one.
    const Eigen::Vector3d now = wind.sampleAt({0.3, 0.2, 1.0}, 0.0).velocity;
    const Eigen::Vector3d later = wind.sampleAt(Vec3d{0.3, 0.2, 1.0} + 3.0 * d.drift, 3.0).velocity;
    EXPECT_GT((now - later).norm(), 0.05);
}

TEST(TimeSmoothness, FadingWindowsAreSmooth)
{
    const WindField wind({WindTerm{LineVortex(LineVortexDef{}), TimeWindow{1.0, 3.0, 0.5}, std::nullopt}}, {});
    expectSmoothInTime(wind, {1.0, 1.5, 2.5, 3.0});
}

}  // namespace
}  // namespace windfx
