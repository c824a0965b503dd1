#include "engine/cache/frame_path.h"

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

TEST(FramePath, DerivedPatternsTagTheStemBeforeTheFrameNumber)
{
    EXPECT_EQ(derivedFramePattern("cache/smoke.####.vdb", "density"), "cache/smoke_density.####.vdb");
    EXPECT_EQ(derivedFramePattern("cache/smoke_####.vdb", "wind"), "cache/smoke_wind_####.vdb");
    EXPECT_EQ(derivedFramePattern("smoke####.vdb", "density"), "smoke_density####.vdb");
    EXPECT_EQ(derivedFramePattern("smoke.####.vdb", "density"), "smoke_density.####.vdb");
    // Only one separator goes: the stem keeps the rest of its dots and underscores.
    EXPECT_EQ(derivedFramePattern("a/shot_v2._####.vdb", "density"), "a/shot_v2._density_####.vdb");
    EXPECT_EQ(derivedFramePattern("a/smoke..####.vdb", "density"), "a/smoke._density.####.vdb");
    // Dots in folders are not separators, and the text after the run is kept whole.
    EXPECT_EQ(derivedFramePattern("shot.v2/f.######.sim.vdb", "wind"), "shot.v2/f_wind.######.sim.vdb");
    EXPECT_EQ(derivedFramePattern("/abs/path/x.#.vdb", "density"), "/abs/path/x_density.#.vdb");
}

TEST(FramePath, DerivedPatternsOfBareRunsAndRunsInFolders)
{
    EXPECT_EQ(derivedFramePattern("####.vdb", "density"), "density_####.vdb");
    EXPECT_EQ(derivedFramePattern("cache/.####.vdb", "density"), "cache/density.####.vdb");
    EXPECT_EQ(derivedFramePattern("cache/####.vdb", "wind"), "cache/wind_####.vdb");
    EXPECT_EQ(derivedFramePattern("shot/####/smoke.vdb", "density"), "shot/####/smoke_density.vdb");
    EXPECT_EQ(derivedFramePattern("shot.1/####/smoke", "density"), "shot.1/####/smoke_density");
    // A derived pattern is a pattern: it expands to the frame's own file.
    EXPECT_EQ(expandFramePattern(derivedFramePattern("cache/smoke.####.vdb", "density"), 72),
              "cache/smoke_density.0072.vdb");
    EXPECT_NO_THROW(checkFramePattern(derivedFramePattern("cache/smoke.####.vdb", "density")));
}

TEST(FramePath, DerivedPatternsNeedExactlyOneHashRun)
{
    EXPECT_THROW(derivedFramePattern("cache/smoke.vdb", "density"), InputError);
    EXPECT_THROW(derivedFramePattern("cache/##/smoke.####.vdb", "density"), InputError);
}

}  // namespace
}  // namespace windfx
