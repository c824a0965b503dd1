#include "engine/frame_path.h"

#include <gtest/gtest.h>

#include "core/errors.h"

namespace windfx {
namespace {

TEST(FramePath, ExpandsTheHashRunToAZeroPaddedFrame)
{
    EXPECT_EQ(expandFramePattern("cache/smoke.####.vdb", 1), "cache/smoke.0001.vdb");
    EXPECT_EQ(expandFramePattern("cache/smoke.####.vdb", 12345), "cache/smoke.12345.vdb");
    EXPECT_EQ(expandFramePattern("a/b_#.vdb", 7), "a/b_7.vdb");
    EXPECT_EQ(expandFramePattern("shot.v2/f.######.vdb", 42), "shot.v2/f.000042.vdb");
}

TEST(FramePath, RejectsPatternsWithoutExactlyOneHashRun)
{
    EXPECT_THROW(checkFramePattern("cache/smoke.vdb"), InputError);
    EXPECT_THROW(checkFramePattern("cache/##/smoke.####.vdb"), InputError);
    EXPECT_THROW(checkFramePattern("cache/smoke.####.bgeo"), InputError);
    EXPECT_NO_THROW(checkFramePattern("cache/smoke.####.vdb"));
}

}  // namespace
}  // namespace windfx
