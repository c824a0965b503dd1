#include "core/mapped_allocator.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <numeric>

namespace windfx {
namespace {

// A column past kMappedBytes is a mapping of its own, given back when freed; a small one is not.
TEST(MappedAllocator, MapsLargeColumnsAndGivesThemBack)
{
    const std::size_t before = mappedBytes();
    {
        Column<float> small(16);
        EXPECT_EQ(mappedBytes(), before);
        const std::size_t n = 4 * kMappedBytes / sizeof(float);
        Column<float> large(n, 1.5f);
        EXPECT_GE(mappedBytes(), before + n * sizeof(float));
        EXPECT_EQ(large[n - 1], 1.5f);
    }
    EXPECT_EQ(mappedBytes(), before);
}

// Growing across the threshold, and far past it, keeps every value (vector's reallocation
// through allocate and deallocate).
TEST(MappedAllocator, ColumnsKeepTheirValuesAsTheyGrow)
{
    const std::size_t before = mappedBytes();
    {
        Column<std::int64_t> ids;
        for (std::int64_t i = 0; i < 200000; ++i) ids.push_back(i * 7);
        std::int64_t wrong = 0;
        for (std::size_t i = 0; i < ids.size(); ++i) wrong += ids[i] != std::int64_t(i) * 7;
        EXPECT_EQ(wrong, 0);
        ids.resize(10);
        ids.shrink_to_fit();
        EXPECT_EQ(mappedBytes(), before);  // 80 bytes: back in the heap
        EXPECT_EQ(std::accumulate(ids.begin(), ids.end(), std::int64_t(0)), 7 * 45);
    }
    EXPECT_EQ(mappedBytes(), before);
}

}  // namespace
}  // namespace windfx
