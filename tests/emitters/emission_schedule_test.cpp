#include "emitters/emission_schedule.h"

#include <gtest/gtest.h>

#include <cmath>

namespace windfx {
namespace {

EmissionSchedule constant(double rate, double start = 0.0, double stop = INFINITY)
{
    EmissionScheduleDef def;
    def.rate = {{0.0, rate}};
    def.start = start, def.stop = stop;
    return EmissionSchedule(def);
}

TEST(EmissionSchedule, ConstantRateBirthsAreEvenlySpaced)
{
    const EmissionSchedule s = constant(400.0);
    EXPECT_DOUBLE_EQ(s.expectedCount(2.5), 1000.0);
    for (int k = 0; k < 1000; k += 37) EXPECT_NEAR(s.timeOfCount(k + 1), (k + 1) / 400.0, 1e-12);
}

TEST(EmissionSchedule, StartAndStopBoundTheEmission)
{
    const EmissionSchedule s = constant(100.0, 1.0, 3.0);
    EXPECT_EQ(s.rate(0.5), 0.0);
    EXPECT_EQ(s.rate(1.5), 100.0);
    EXPECT_EQ(s.rate(3.0), 0.0);
    EXPECT_EQ(s.expectedCount(0.9), 0.0);
    EXPECT_DOUBLE_EQ(s.expectedCount(2.0), 100.0);
    EXPECT_DOUBLE_EQ(s.expectedCount(10.0), 200.0);
    EXPECT_NEAR(s.timeOfCount(1.0), 1.01, 1e-12);
    EXPECT_NEAR(s.timeOfCount(200.0), 3.0, 1e-12);
    EXPECT_TRUE(std::isinf(s.timeOfCount(200.5)));
}

// Keys (0, 0), (2, 200), (4, 200), (5, 0): a ramp up, a hold, a ramp down.
EmissionSchedule ramp()
{
    EmissionScheduleDef def;
    def.rate = {{0.0, 0.0}, {2.0, 200.0}, {4.0, 200.0}, {5.0, 0.0}};
    return EmissionSchedule(def);
}

TEST(EmissionSchedule, KeyframedRateIsLinearBetweenKeysAndItsCountIsTheExactIntegral)
{
    const EmissionSchedule s = ramp();
    EXPECT_DOUBLE_EQ(s.rate(1.0), 100.0);
    EXPECT_DOUBLE_EQ(s.rate(4.5), 100.0);
    EXPECT_DOUBLE_EQ(s.rate(6.0), 0.0);
    EXPECT_DOUBLE_EQ(s.expectedCount(1.0), 50.0);   // ½ · 1 · 100
    EXPECT_DOUBLE_EQ(s.expectedCount(2.0), 200.0);  // ½ · 2 · 200
    EXPECT_DOUBLE_EQ(s.expectedCount(4.0), 600.0);
    EXPECT_DOUBLE_EQ(s.expectedCount(5.0), 700.0);
    EXPECT_DOUBLE_EQ(s.expectedCount(9.0), 700.0);
    // The inverse: E(t) = 50 t² on the first ramp.
    EXPECT_NEAR(s.timeOfCount(50.0), 1.0, 1e-12);
    EXPECT_NEAR(s.timeOfCount(8.0), 0.4, 1e-12);
    EXPECT_NEAR(s.timeOfCount(400.0), 3.0, 1e-12);
    EXPECT_NEAR(s.timeOfCount(700.0), 5.0, 1e-9);
    EXPECT_TRUE(std::isinf(s.timeOfCount(701.0)));
    for (double c = 1.0; c < 700.0; c += 13.7) EXPECT_NEAR(s.expectedCount(s.timeOfCount(c)), c, 1e-9) << c;
}

TEST(EmissionSchedule, BurstsAreBornAtTheirTimeBetweenTheContinuousBirths)
{
    EmissionScheduleDef def;
    def.rate = {{0.0, 10.0}};
    def.bursts = {{0.55, 100}, {2.0, 5}};
    const EmissionSchedule s(def);
    EXPECT_DOUBLE_EQ(s.expectedCount(0.5), 5.0);
    EXPECT_DOUBLE_EQ(s.expectedCount(0.55), 105.5);
    EXPECT_NEAR(s.timeOfCount(5.0), 0.5, 1e-12);  // the 5th continuous birth
    EXPECT_EQ(s.timeOfCount(6.0), 0.55);          // then the burst's 100
    EXPECT_EQ(s.timeOfCount(105.0), 0.55);
    EXPECT_NEAR(s.timeOfCount(106.0), 0.6, 1e-12);  // the 6th continuous birth
    EXPECT_EQ(s.timeOfCount(121.0), 2.0);           // 20 continuous + 100: the next is the burst
}

TEST(EmissionSchedule, NoRateNoBirths)
{
    const EmissionSchedule s = constant(0.0);
    EXPECT_EQ(s.expectedCount(100.0), 0.0);
    EXPECT_TRUE(std::isinf(s.timeOfCount(1.0)));
}

}  // namespace
}  // namespace windfx
