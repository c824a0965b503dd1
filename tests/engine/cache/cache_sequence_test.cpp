#include "engine/cache/cache_sequence.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>

#include "core/errors.h"

namespace windfx {
namespace {

namespace fs = std::filesystem;

class CacheSequenceFolder : public ::testing::Test {
protected:
    void SetUp() override
    {
        mDir = fs::temp_directory_path() / ("windfx_cache_sequence_test_" + std::to_string(::getpid()) + "_" +
                                            ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(mDir);
        fs::create_directories(mDir);
    }
    void TearDown() override { fs::remove_all(mDir); }
    void touch(const std::string& name) { std::ofstream(mDir / name) << "x"; }
    fs::path mDir;
};

TEST(CacheSequence, TheLastDigitRunIsTheFrameNumber)
{
    const FrameName smoke = parseFrameName("smoke.0012.vdb");
    ASSERT_TRUE(smoke.frame.has_value());
    EXPECT_EQ(*smoke.frame, 12);
    EXPECT_EQ(smoke.prefix, "smoke.");
    EXPECT_EQ(smoke.suffix, ".vdb");
    EXPECT_EQ(smoke.digits, 4);
    const FrameName shot = parseFrameName("shot2_dust_17.vdb");
    EXPECT_EQ(*shot.frame, 17);
    EXPECT_EQ(shot.prefix, "shot2_dust_");
    EXPECT_FALSE(parseFrameName("wind.vdb").frame.has_value());
    EXPECT_EQ(parseFrameName("wind.vdb").prefix, "wind.vdb");
    // Too many digits for an int64: not a frame number.
    EXPECT_FALSE(parseFrameName("x.1234567890123456789.vdb").frame.has_value());
}

// A sharded run's part: the frame number comes before the part tag, so each part is a sequence.
TEST(CacheSequence, APartFilesFrameNumberIsBeforeItsPartTag)
{
    const FrameName part = parseFrameName("storm.0012.part-1-of-3.vdb");
    ASSERT_TRUE(part.frame.has_value());
    EXPECT_EQ(*part.frame, 12);
    EXPECT_EQ(part.prefix, "storm.");
    EXPECT_EQ(part.suffix, ".part-1-of-3.vdb");
    EXPECT_EQ(part.digits, 4);
    EXPECT_EQ(*parseFrameName("storm.0012.part-10-of-64").frame, 12);
    // Not a part tag: the last run as before.
    EXPECT_EQ(*parseFrameName("storm.0012.part-2.vdb").frame, 2);
}

TEST(CacheSequence, FramePathKeepsThePadding)
{
    const CacheSequence s{"cache", "smoke.", ".vdb", 4, {}};
    EXPECT_EQ(s.pattern(), fs::path("cache/smoke.####.vdb"));
    EXPECT_EQ(s.framePath(7), fs::path("cache/smoke.0007.vdb"));
    EXPECT_EQ(s.framePath(12345), fs::path("cache/smoke.12345.vdb"));
    const CacheSequence one = sequenceOfFile("a/wind.vdb");
    EXPECT_FALSE(one.numbered());
    EXPECT_EQ(one.pattern(), fs::path("a/wind.vdb"));
}

TEST_F(CacheSequenceFolder, GroupsFilesByPatternAndListsStaleTemporaries)
{
    for (const char* name : {"smoke.0002.vdb", "smoke.0001.vdb", "smoke.10000.vdb", "dust.01.vdb", "wind.vdb",
                             "notes.txt", ".hidden.vdb", ".smoke.0003.vdb.tmp-4242", ".smoke.0003.vdb.tmp-x"})
        touch(name);
    fs::create_directories(mDir / "sub.0001.vdb");  // a folder is not a frame
    const CacheFolder folder = scanCacheFolder(mDir);
    ASSERT_EQ(folder.sequences.size(), 3u);
    EXPECT_EQ(folder.sequences[0].pattern(), mDir / "dust.##.vdb");
    const CacheSequence& smoke = folder.sequences[1];
    EXPECT_EQ(smoke.pattern(), mDir / "smoke.####.vdb");
    ASSERT_EQ(smoke.frames.size(), 3u);
    EXPECT_EQ(*smoke.frames[0].frame, 1);
    EXPECT_EQ(*smoke.frames[1].frame, 2);
    EXPECT_EQ(*smoke.frames[2].frame, 10000);
    EXPECT_EQ(smoke.frames[2].path, mDir / "smoke.10000.vdb");
    EXPECT_EQ(folder.sequences[2].pattern(), mDir / "wind.vdb");
    EXPECT_FALSE(folder.sequences[2].frames[0].frame.has_value());

    ASSERT_EQ(folder.temporaries.size(), 1u) << "only .NAME.tmp-PID is a writer's temporary";
    EXPECT_EQ(folder.temporaries[0].finalName, "smoke.0003.vdb");
    EXPECT_EQ(folder.temporaries[0].pid, 4242);
    EXPECT_EQ(*folder.temporaries[0].frame, 3);
}

TEST_F(CacheSequenceFolder, AFrameNumberMayAppearTwice)
{
    touch("a.1.vdb");
    touch("a.0001.vdb");
    const CacheFolder folder = scanCacheFolder(mDir);
    ASSERT_EQ(folder.sequences.size(), 1u);
    EXPECT_EQ(folder.sequences[0].padding, 1);
    ASSERT_EQ(folder.sequences[0].frames.size(), 2u);
    EXPECT_EQ(*folder.sequences[0].frames[0].frame, *folder.sequences[0].frames[1].frame);
}

TEST_F(CacheSequenceFolder, NotAFolderIsAnInputError)
{
    touch("file.vdb");
    EXPECT_THROW(scanCacheFolder(mDir / "file.vdb"), InputError);
    EXPECT_THROW(scanCacheFolder(mDir / "missing"), InputError);
}

}  // namespace
}  // namespace windfx
