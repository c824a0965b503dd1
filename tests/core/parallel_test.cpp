#include "core/parallel.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <atomic>
#include <vector>

namespace windfx {
namespace {

TEST(ForEachChunk, CoversEveryIndexOnceWithAlignedChunks)
{
    for (std::size_t n : {0u, 1u, 511u, 512u, 513u, 10000u}) {
        std::vector<int> hits(n, 0);
        std::atomic<bool> aligned{true};
        forEachChunk(n, 512, [&](std::size_t begin, std::size_t end) {
            if (begin % 512 != 0 || end - begin > 512 || end > n) aligned = false;
            for (std::size_t i = begin; i < end; ++i) ++hits[i];
        });
        EXPECT_TRUE(aligned) << "n=" << n;
        for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(hits[i], 1) << "n=" << n << " i=" << i;
    }
}

TEST(ForEachChunk, SerialScopeRunsOnTheCallingThread)
{
    const auto caller = std::this_thread::get_id();
    std::atomic<int> foreign{0};
    {
        SerialScope serial;
        EXPECT_FALSE(parallelEnabled());
        forEachChunk(100000, 64, [&](std::size_t, std::size_t) {
            if (std::this_thread::get_id() != caller) ++foreign;
        });
    }
    EXPECT_TRUE(parallelEnabled());
    EXPECT_EQ(foreign.load(), 0);
}

}  // namespace
}  // namespace windfx
