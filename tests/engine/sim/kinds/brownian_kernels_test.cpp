#include "engine/sim/kinds/brownian_kernels.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include "core/simd_dispatch.h"
#include "emitters/births.h"
#include "emitters/counter_rng.h"

namespace windfx {
namespace {

// Box–Muller in float against the same formula in double on the same random words, and the
// normals' moments: mean 0, variance 1, uncorrelated axes, a Gaussian's fourth moment 3.
TEST(BrownianKernels, GaussianKicksAreBoxMullerNormals)
{
    const BrownianKernels* paths[3];
    const std::size_t pathCount = availableBrownianKernels(paths);
    const std::size_t n = 1 << 16;
    std::vector<std::uint32_t> words[4];
    CounterRng rng(77, 1, 2);
    for (auto& w : words) w.resize(n);
    for (std::size_t i = 0; i < n; ++i)
        for (auto& w : words) w[i] = static_cast<std::uint32_t>(rng.nextBits() >> 32);
    words[0][0] = 0, words[1][0] = 0xffffffffu;  // the smallest uniform and the largest angle
    const std::uint32_t* const bits[4] = {words[0].data(), words[1].data(), words[2].data(), words[3].data()};
    for (std::size_t k = 0; k < pathCount; ++k) {
        SCOPED_TRACE(std::string(paths[k]->name));
        std::vector<float> v[3];
        for (auto& c : v) c.assign(n + 1, 0.5f);
        paths[k]->gaussianKicks(bits, n - 3, 2.0f, v[0].data(), v[1].data(), v[2].data());
        double worst = 0.0, sum[3] = {}, square[3] = {}, fourth[3] = {}, cross = 0.0;
        for (std::size_t i = 0; i + 3 < n; ++i) {
            auto uniform = [&](int w) { return double((words[w][i] >> 9) * 2u + 1u) * 0x1.0p-24; };
            const double r1 = std::sqrt(-2.0 * std::log(uniform(0)));
            const double r2 = std::sqrt(-2.0 * std::log(uniform(2)));
            const double phi1 = 2.0 * M_PI * uniform(1), phi2 = 2.0 * M_PI * uniform(3);
            const double want[3] = {r1 * std::cos(phi1), r1 * std::sin(phi1), r2 * std::cos(phi2)};
            for (int a = 0; a < 3; ++a) {
                const double got = (double(v[a][i]) - 0.5) / 2.0;
                worst = std::max(worst, std::abs(got - want[a]));
                sum[a] += got, square[a] += got * got, fourth[a] += got * got * got * got;
            }
            cross += (double(v[0][i]) - 0.5) * (double(v[2][i]) - 0.5) / 4.0;
        }
        EXPECT_LT(worst, 4e-6) << "float Box–Muller within rounding of the double formula";
        EXPECT_GT(worst, 0.0);
        const double count = double(n - 3);
        for (int a = 0; a < 3; ++a) {
            EXPECT_NEAR(sum[a] / count, 0.0, 0.02) << a;
            EXPECT_NEAR(square[a] / count, 1.0, 0.02) << a;
            EXPECT_NEAR(fourth[a] / count, 3.0, 0.15) << a;
        }
        EXPECT_NEAR(cross / count, 0.0, 0.02);
        for (int a = 0; a < 3; ++a)
            for (std::size_t i = n - 3; i <= n; ++i) ASSERT_EQ(v[a][i], 0.5f) << "written past the count";
    }
}

// The kicks drawn in the kernel are the kicks of the words CounterRng gives, bit for bit.
TEST(BrownianKernels, CounterGaussianKicksDrawTheCounterRngWords)
{
    const BrownianKernels* paths[3];
    const std::size_t pathCount = availableBrownianKernels(paths);
    const std::size_t n = 1003;
    const std::uint64_t seed = 0x1234567887654321ULL;
    const std::uint32_t stream = 0xB7;
    std::vector<std::int64_t> ids(n);
    std::vector<std::uint32_t> words[4];
    for (auto& w : words) w.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        ids[i] = particleId(std::uint32_t(i % 3), 1000 * i + 7);
        CounterRng rng(seed, stream, static_cast<std::uint64_t>(ids[i]));
        const std::uint64_t a = rng.nextBits(), b = rng.nextBits();
        words[0][i] = std::uint32_t(a), words[1][i] = std::uint32_t(a >> 32);
        words[2][i] = std::uint32_t(b), words[3][i] = std::uint32_t(b >> 32);
    }
    const std::uint32_t* const bits[4] = {words[0].data(), words[1].data(), words[2].data(), words[3].data()};
    const std::uint64_t prefix = mix64(mix64(seed + 0x9e3779b97f4a7c15ULL) ^ stream);
    for (std::size_t k = 0; k < pathCount; ++k) {
        SCOPED_TRACE(std::string(paths[k]->name));
        std::vector<float> want[3], got[3];
        for (int a = 0; a < 3; ++a) want[a].assign(n + 1, 0.25f * float(a)), got[a] = want[a];
        paths[k]->gaussianKicks(bits, n, 0.7f, want[0].data(), want[1].data(), want[2].data());
        paths[k]->counterGaussianKicks(prefix, ids.data(), n, 0.7f, got[0].data(), got[1].data(), got[2].data());
        for (int a = 0; a < 3; ++a) {
            for (std::size_t i = 0; i <= n; ++i) ASSERT_EQ(got[a][i], want[a][i]) << a << " " << i;
            EXPECT_NE(got[a][n / 2], 0.25f * float(a)) << "kicked";
        }
    }
}

// Every level this CPU runs is among the tables, the portable one always, best first.
TEST(BrownianKernels, EveryLevelThisCpuRunsHasItsKernels)
{
    const BrownianKernels* paths[3];
    const std::size_t count = availableBrownianKernels(paths);
    ASSERT_GE(count, 1u);
    EXPECT_EQ(paths[count - 1]->name, "portable");
    EXPECT_EQ(brownianKernels().name, simdLevelName(chosenSimdLevel()));
}

}  // namespace
}  // namespace windfx
