#include "core/file_write_buffer.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/vfs.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <ostream>
#include <random>
#include <sstream>
#include <string>

#include "tests/file_contents.h"

namespace windfx {
namespace {

namespace fs = std::filesystem;

constexpr std::size_t kMiB = std::size_t(1) << 20;

// The same stream operations on a file through FileWriteBuffer and on a stringstream, the model.
struct Twin {
    std::ostream& file;
    std::stringstream model;
    void write(const std::string& bytes)
    {
        file.write(bytes.data(), std::streamsize(bytes.size()));
        model.write(bytes.data(), std::streamsize(bytes.size()));
    }
    void seek(std::streamoff at)
    {
        file.seekp(at);
        model.seekp(at);
    }
    void seekEnd()
    {
        file.seekp(0, std::ios_base::end);
        model.seekp(0, std::ios_base::end);
    }
};

std::string bytesOf(std::mt19937& rng, std::size_t n)
{
    std::string s(n, '\0');
    for (char& c : s) c = char(rng() & 0xFF);
    return s;
}

class FileWriteBufferTest : public ::testing::TestWithParam<bool> {
protected:
    void SetUp() override
    {
        mDir = fs::temp_directory_path() / ("windfx_file_write_buffer_test_" + std::to_string(::getpid()));
        fs::create_directories(mDir);
        mPath = mDir / "out.bin";
    }
    void TearDown() override { fs::remove_all(mDir); }
    // Direct where this filesystem takes it (GetParam()), else through the page cache.
    int open(bool& direct)
    {
        if (GetParam()) return openForWriting(mPath, direct);
        direct = false;
        return ::open(mPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    }
    // Flushes the stream, closes the file and checks that it holds what the model holds.
    void expectTheModel(std::ostream& os, const FileWriteBuffer& buffer, int fd, const Twin& twin,
                        const std::string& what)
    {
        os.flush();
        EXPECT_EQ(buffer.error(), 0) << what;
        ::close(fd);
        const std::string expected = twin.model.str();
        ASSERT_EQ(fs::file_size(mPath), expected.size()) << what;
        EXPECT_TRUE(test::fileContents(mPath) == expected) << what;
    }
    fs::path mDir, mPath;
};

// Every length around the block and buffer sizes: the partial last block is written whole.
TEST_P(FileWriteBufferTest, AnyLengthIsWrittenExactly)
{
    std::mt19937 rng(1);
    for (std::size_t n : {std::size_t(0), std::size_t(1), std::size_t(4095), std::size_t(4096), std::size_t(4097),
                          4 * kMiB - 1, 4 * kMiB, 4 * kMiB + 1, 9 * kMiB + 12345}) {
        bool direct = false;
        const int fd = open(direct);
        ASSERT_GE(fd, 0);
        const std::string bytes = bytesOf(rng, n);
        {
            FileWriteBuffer buffer(fd, direct);
            std::ostream os(&buffer);
            // In pieces of every size, as OpenVDB and the page writer give them.
            std::size_t at = 0;
            while (at < n) {
                const std::size_t k = std::min<std::size_t>(n - at, 1 + rng() % (3 * kMiB / 2));
                os.write(bytes.data() + at, std::streamsize(k));
                at += k;
            }
            os.flush();
            EXPECT_EQ(buffer.error(), 0);
            EXPECT_TRUE(os.good());
        }
        ::close(fd);
        EXPECT_EQ(fs::file_size(mPath), n);
        EXPECT_TRUE(test::fileContents(mPath) == bytes) << n << " bytes";
    }
}

// Seeks back, into the block being filled and far behind it, rewrites across the buffer's
// start, a flush in the middle, and tellp everywhere: the file holds what a stringstream holds.
TEST_P(FileWriteBufferTest, WritesBehindAndSeeksGiveTheBytesAStringStreamHolds)
{
    std::mt19937 rng(7);
    for (int trial = 0; trial < 4; ++trial) {
        bool direct = false;
        const int fd = open(direct);
        ASSERT_GE(fd, 0);
        {
            FileWriteBuffer buffer(fd, direct);
            std::ostream os(&buffer);
            Twin twin{os, {}};
            for (int op = 0; op < 200; ++op) {
                const std::streamoff end = std::streamoff(twin.model.str().size());
                const unsigned kind = rng() % 10;
                if (kind < 5) {
                    twin.write(bytesOf(rng, 1 + rng() % (kind == 0 ? 3 * kMiB : 9000)));
                } else if (kind < 8 && end > 0) {
                    // Back to anywhere, often just behind the buffer's start, and write a little,
                    // sometimes past the old end.
                    const std::streamoff at = std::streamoff(rng() % std::uint64_t(end));
                    twin.seek(at);
                    twin.write(bytesOf(rng, 1 + rng() % 20000));
                    if (rng() % 2) twin.seekEnd();
                } else if (kind == 8) {
                    os.flush();
                    ASSERT_EQ(buffer.error(), 0);
                } else {
                    twin.seekEnd();
                }
                ASSERT_EQ(std::streamoff(os.tellp()), std::streamoff(twin.model.tellp())) << "op " << op;
            }
            expectTheModel(os, buffer, fd, twin,
                           "trial " + std::to_string(trial) + (direct ? ", direct" : ", buffered"));
        }
    }
}

// A write that starts behind the buffer's first block and runs on past the end (the buffer holds
// the file from 4 MiB on here), then a flush, a write behind the kept partial block, and more.
TEST_P(FileWriteBufferTest, AWriteAcrossTheBuffersStartAndPastTheEndLandsInOrder)
{
    std::mt19937 rng(3);
    bool direct = false;
    const int fd = open(direct);
    ASSERT_GE(fd, 0);
    {
        FileWriteBuffer buffer(fd, direct);
        std::ostream os(&buffer);
        Twin twin{os, {}};
        twin.write(bytesOf(rng, 4 * kMiB + 100));
        twin.seek(std::streamoff(4 * kMiB - 50));
        twin.write(bytesOf(rng, 300));
        twin.write(bytesOf(rng, 7));
        twin.seekEnd();
        twin.write(bytesOf(rng, 5000));
        os.flush();
        twin.seek(std::streamoff(4 * kMiB + 4096 + 10));
        twin.write(bytesOf(rng, 20));
        twin.seek(std::streamoff(4 * kMiB + 4096 - 3));
        twin.write(bytesOf(rng, 6));
        twin.seekEnd();
        twin.write(bytesOf(rng, 4 * kMiB));
        EXPECT_EQ(std::streamoff(os.tellp()), std::streamoff(twin.model.tellp()));
        expectTheModel(os, buffer, fd, twin, direct ? "direct" : "buffered");
    }
}

TEST_P(FileWriteBufferTest, ASeekBeyondTheEndIsRefused)
{
    bool direct = false;
    const int fd = open(direct);
    ASSERT_GE(fd, 0);
    {
        FileWriteBuffer buffer(fd, direct);
        std::ostream os(&buffer);
        os << "twelve bytes";
        os.seekp(13);
        EXPECT_TRUE(os.fail());
        os.clear();
        os.seekp(12);
        EXPECT_FALSE(os.fail());
        os << "!";
        os.flush();
    }
    ::close(fd);
    EXPECT_EQ(test::fileContents(mPath), "twelve bytes!");
}

INSTANTIATE_TEST_SUITE_P(Modes, FileWriteBufferTest, ::testing::Values(false, true),
                         [](const auto& info) { return info.param ? "DirectWhereTaken" : "PageCache"; });

// This machine's temporary folder is written directly when it is a local disk filesystem, unless
// WINDFX_DIRECT_WRITES=off; a memory filesystem goes through the page cache.
TEST(OpenForWriting, DirectOnALocalDiskAndThroughThePageCacheOnTmpfs)
{
    const fs::path shm = "/dev/shm";
    if (fs::is_directory(shm)) {
        const fs::path path = shm / ("windfx_open_for_writing_" + std::to_string(::getpid()));
        bool direct = true;
        const int fd = openForWriting(path, direct);
        ASSERT_GE(fd, 0);
        EXPECT_FALSE(direct) << "tmpfs takes no O_DIRECT";
        ::close(fd);
        fs::remove(path);
    }
    const fs::path here = fs::temp_directory_path() / ("windfx_open_for_writing_" + std::to_string(::getpid()));
    bool direct = false;
    const int fd = openForWriting(here, direct);
    ASSERT_GE(fd, 0);
    const int flags = ::fcntl(fd, F_GETFL);
    EXPECT_EQ((flags & O_DIRECT) != 0, direct) << "the descriptor is what openForWriting says";
    struct statfs info {};
    ASSERT_EQ(::statfs(fs::temp_directory_path().c_str(), &info), 0);
    const long type = static_cast<long>(info.f_type);
    if (type == 0xEF53 || type == 0x58465342 || type == 0x9123683E)  // ext4, XFS, Btrfs
        EXPECT_TRUE(direct) << "a local disk filesystem is written directly";
    else
        EXPECT_FALSE(direct);
    // WINDFX_DIRECT_WRITES=off: through the page cache wherever the file is.
    ::setenv("WINDFX_DIRECT_WRITES", "off", 1);
    bool forced = true;
    const int off = openForWriting(here, forced);
    ::unsetenv("WINDFX_DIRECT_WRITES");
    ASSERT_GE(off, 0);
    EXPECT_FALSE(forced);
    EXPECT_EQ(::fcntl(off, F_GETFL) & O_DIRECT, 0);
    ::close(off);
    ::close(fd);
    fs::remove(here);
}

}  // namespace
}  // namespace windfx
