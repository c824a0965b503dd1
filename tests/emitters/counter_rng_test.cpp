#include "emitters/counter_rng.h"

#include <gtest/gtest.h>

#include <cmath>

namespace windfx {
namespace {

TEST(CounterRng, IsAPureFunctionOfItsKey)
{
    CounterRng a(7, 3, 1000), b(7, 3, 1000);
    for (int i = 0; i < 10; ++i) EXPECT_EQ(a.nextBits(), b.nextBits());
    // Any change of seed, emitter or index gives a different sequence.
    EXPECT_NE(CounterRng(7, 3, 1000).nextBits(), CounterRng(8, 3, 1000).nextBits());
    EXPECT_NE(CounterRng(7, 3, 1000).nextBits(), CounterRng(7, 4, 1000).nextBits());
    EXPECT_NE(CounterRng(7, 3, 1000).nextBits(), CounterRng(7, 3, 1001).nextBits());
}

TEST(CounterRng, UniformHasTheMomentsOfU01)
{
    // Mean 1/2 and variance 1/12, over one draw from each of many keys (the way emitters use it).
    const int n = 200000;
    double sum = 0, sumSquares = 0;
    for (int k = 0; k < n; ++k) {
        CounterRng rng(1, 0, static_cast<std::uint64_t>(k));
        const double u = rng.uniform();
        ASSERT_GE(u, 0.0);
        ASSERT_LT(u, 1.0);
        sum += u, sumSquares += u * u;
    }
    const double mean = sum / n, variance = sumSquares / n - mean * mean;
    EXPECT_NEAR(mean, 0.5, 4 * std::sqrt(1.0 / 12 / n));
    EXPECT_NEAR(variance, 1.0 / 12, 0.002);
}

}  // namespace
}  // namespace windfx
