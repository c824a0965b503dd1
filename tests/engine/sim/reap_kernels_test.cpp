#include "engine/sim/reap_kernels.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include "core/simd_dispatch.h"
#include "emitters/counter_rng.h"

namespace windfx {
namespace {

// Every cause on its own and in combination (a killed particle that is also old, outside and
// NaN is killed), the box's faces exactly, and a count that is not a whole number of vectors:
// the marks and the counts against the rule written out per particle.
TEST(ReapKernels, DeathMarksGiveEachParticleItsFirstCause)
{
    const ReapKernels* paths[3];
    const std::size_t pathCount = availableReapKernels(paths);
    const std::size_t n = 1037;
    const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
    std::vector<float> p[3], v[3], age(n), life(n);
    for (auto& c : p) c.resize(n);
    for (auto& c : v) c.resize(n);
    std::vector<std::uint8_t> killed(n);
    CounterRng rng(9, 9, 9);
    const float lo[3] = {-1.0f, -2.0f, 0.0f}, hi[3] = {3.0f, 2.0f, 5.0f};
    for (std::size_t i = 0; i < n; ++i) {
        for (int a = 0; a < 3; ++a) {
            p[a][i] = float(rng.uniform(lo[a] - 0.5, hi[a] + 0.5));
            v[a][i] = float(rng.uniform(-3.0, 3.0));
        }
        if (i % 17 == 0) p[int(i % 3)][i] = (i % 2 ? lo : hi)[i % 3];  // exactly on a face: inside
        if (i % 23 == 0) v[int(i % 3)][i] = i % 2 ? nan : -inf;
        if (i % 29 == 0) p[int(i % 3)][i] = i % 2 ? inf : nan;
        age[i] = float(rng.uniform(0.0, 4.0)), life[i] = float(rng.uniform(1.0, 4.0));
        if (i % 31 == 0) life[i] = age[i];  // exactly its life: dies of age
        killed[i] = rng.uniform() < 0.05 ? std::uint8_t(1 + i % 200) : 0;
    }
    for (const bool bounded : {true, false}) {
        std::vector<std::uint8_t> want(n);
        std::uint64_t wantCounts[5] = {};
        for (std::size_t i = 0; i < n; ++i) {
            bool finite = true, inside = true;
            for (int a = 0; a < 3; ++a) {
                finite = finite && std::isfinite(p[a][i]) && std::isfinite(v[a][i]);
                inside = inside && p[a][i] >= lo[a] && p[a][i] <= hi[a];
            }
            want[i] = killed[i] ? 4 : !finite ? 3 : (bounded && !inside) ? 2 : age[i] >= life[i] ? 1 : 0;
            ++wantCounts[want[i]];
        }
        for (int c = 1; c < 5; ++c) {
            if (c == 2 && !bounded) continue;  // nothing is outside without a box
            ASSERT_GT(wantCounts[c], 10u) << "the test must exercise cause " << c;
        }
        for (std::size_t k = 0; k < pathCount; ++k) {
            SCOPED_TRACE(std::string(paths[k]->name) + (bounded ? " bounded" : " unbounded"));
            const DeathMarkInput in{{p[0].data(), p[1].data(), p[2].data()},
                                    {v[0].data(), v[1].data(), v[2].data()},
                                    age.data(),
                                    life.data(),
                                    killed.data(),
                                    {lo[0], lo[1], lo[2]},
                                    {hi[0], hi[1], hi[2]},
                                    bounded};
            std::vector<std::uint8_t> got(n + 1, 99);
            std::uint64_t counts[5] = {7, 0, 0, 0, 0};
            paths[k]->deathMarks(in, 0, 517, got.data(), counts);  // in two ranges, the second unaligned
            paths[k]->deathMarks(in, 517, n, got.data(), counts);
            for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(got[i], want[i]) << "particle " << i;
            EXPECT_EQ(got[n], 99) << "wrote past the end";
            EXPECT_EQ(counts[0], 7u) << "counts[0] is not the kernel's";
            for (int c = 1; c < 5; ++c) EXPECT_EQ(counts[c], wantCounts[c]) << "cause " << c;
        }
    }
}

// Every level this CPU runs is among the tables, the portable one always, best first.
TEST(ReapKernels, EveryLevelThisCpuRunsHasItsKernels)
{
    const ReapKernels* paths[3];
    const std::size_t count = availableReapKernels(paths);
    ASSERT_GE(count, 1u);
    EXPECT_EQ(paths[count - 1]->name, "portable");
    EXPECT_EQ(reapKernels().name, simdLevelName(chosenSimdLevel()));
}

}  // namespace
}  // namespace windfx
