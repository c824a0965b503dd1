#include "core/atomic_file.h"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/errors.h"
#include "tests/file_contents.h"

namespace windfx {
namespace {

namespace fs = std::filesystem;

class AtomicFile : public ::testing::Test {
protected:
    void SetUp() override
    {
        mDir = fs::temp_directory_path() / ("windfx_atomic_file_test_" + std::to_string(::getpid()) + "_" +
                                            ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(mDir);
        fs::create_directories(mDir);
    }
    void TearDown() override { fs::remove_all(mDir); }
    std::vector<std::string> names() const
    {
        std::vector<std::string> out;
        for (const auto& e : fs::directory_iterator(mDir)) out.push_back(e.path().filename().string());
        std::sort(out.begin(), out.end());
        return out;
    }
    fs::path mDir;
};

TEST_F(AtomicFile, WritesTheWholeFileAndLeavesNoTemporary)
{
    const fs::path path = mDir / "sub" / "a.txt";
    writeFileAtomically(path, [](std::ostream& os) {
        for (int i = 0; i < 300000; ++i) os << i << '\n';  // several of the writer's 1 MiB buffers
    });
    std::ostringstream expected;
    for (int i = 0; i < 300000; ++i) expected << i << '\n';
    EXPECT_EQ(test::fileContents(path), expected.str());
    EXPECT_EQ(std::distance(fs::directory_iterator(mDir / "sub"), fs::directory_iterator()), 1);
}

TEST_F(AtomicFile, AStagedFileAppearsOnlyWhenCommittedAndVanishesWhenNot)
{
    const fs::path path = mDir / "state";
    writeFileAtomically(path, [](std::ostream& os) { os << "old"; });
    {
        StagedFile staged(path, [](std::ostream& os) { os << "new"; });
        EXPECT_EQ(test::fileContents(path), "old") << "staged, not yet in place";
        EXPECT_EQ(names(), (std::vector<std::string>{temporaryPathFor(path).filename().string(), "state"}));
        EXPECT_EQ(test::fileContents(temporaryPathFor(path)), "new") << "the bytes are already written";
    }
    EXPECT_EQ(names(), std::vector<std::string>{"state"}) << "dropped uncommitted: the temporary is removed";
    EXPECT_EQ(test::fileContents(path), "old");
    StagedFile staged(path, [](std::ostream& os) { os << "new"; });
    staged.commit();
    EXPECT_EQ(test::fileContents(path), "new");
    EXPECT_EQ(names(), std::vector<std::string>{"state"});
}

TEST_F(AtomicFile, AFailingWriterKeepsTheOldFileAndRemovesTheTemporary)
{
    const fs::path path = mDir / "a.txt";
    std::ofstream(path) << "old";
    EXPECT_THROW(writeFileAtomically(path,
                                     [](std::ostream& os) {
                                         os << "half of the new";
                                         throw RuntimeError("the writer gave up");
                                     }),
                 RuntimeError);
    EXPECT_EQ(test::fileContents(path), "old");
    EXPECT_EQ(names(), std::vector<std::string>{"a.txt"});
}

// A file-size limit (RLIMIT_FSIZE) stands in for a full disk: the write fails part way with EFBIG.
// Run in a child process, since the limit would bind every later test.
TEST_F(AtomicFile, AFileSizeLimitIsAClearErrorAndTheOldFileSurvives)
{
    const fs::path text = mDir / "a.txt";
    std::ofstream(text) << "old";
    std::fflush(nullptr);
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
        reportFileSizeLimitAsError();
        // 1 MB against 200 kB: the limit meets the flush; 12 MB against 6 MB: a block written on
        // its own thread meets it.
        int failures = 0;
        for (const auto& [lines, bytes] : {std::pair{100000, 200000}, std::pair{1200000, 6000000}}) {
            const rlimit limit{rlim_t(bytes), rlim_t(bytes)};
            ::setrlimit(RLIMIT_FSIZE, &limit);
            try {
                writeFileAtomically(text, [lines = lines](std::ostream& os) {
                    for (int i = 0; i < lines; ++i) os << "0123456789";
                });
            } catch (const RuntimeError& e) {
                const std::string m = e.what();
                failures += m.find(text.string()) != std::string::npos && m.find("File too large") != std::string::npos;
            }
        }
        ::_exit(failures == 2 ? 0 : 1);
    }
    int status = 0;
    ::waitpid(child, &status, 0);
    ASSERT_TRUE(WIFEXITED(status)) << "the child was killed (SIGXFSZ?) instead of reporting the limit";
    EXPECT_EQ(WEXITSTATUS(status), 0) << "the write must fail with a message naming the file and EFBIG";
    EXPECT_EQ(test::fileContents(text), "old");
    EXPECT_EQ(names(), (std::vector<std::string>{"a.txt"})) << "no temporaries left";
}

TEST_F(AtomicFile, AnUnwritableFolderIsAnError)
{
    std::ofstream(mDir / "file") << "x";
    EXPECT_THROW(writeFileAtomically(mDir / "file" / "a.txt", [](std::ostream& os) { os << "x"; }), RuntimeError);
    // /proc refuses new files even to root, so this holds whoever runs the tests.
    EXPECT_THROW(writeFileAtomically("/proc/windfx_test.txt", [](std::ostream& os) { os << "x"; }), RuntimeError);
}

TEST(TemporaryName, RecognisesOnlyTheWritersTemporaries)
{
    EXPECT_TRUE(isTemporaryName(temporaryPathFor("cache/smoke.0001.vdb").filename().string()));
    EXPECT_TRUE(isTemporaryName(".smoke.0001.vdb.tmp-123"));
    EXPECT_FALSE(isTemporaryName("smoke.0001.vdb"));
    EXPECT_FALSE(isTemporaryName(".smoke.0001.vdb.state"));
    EXPECT_FALSE(isTemporaryName(".smoke.0001.vdb.tmp-"));
    EXPECT_FALSE(isTemporaryName(".smoke.0001.vdb.tmp-12a"));
}

}  // namespace
}  // namespace windfx
