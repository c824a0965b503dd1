#include "core/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <memory>
#include <streambuf>
#include <string>
#include <vector>

#include "core/errors.h"

namespace windfx {

namespace {

// A stream buffer onto a file descriptor that remembers the errno of the first failed write, so
// the error message can say why ("No space left on device", "File too large").
class FileDescriptorBuffer final : public std::streambuf {
public:
    explicit FileDescriptorBuffer(int fd) : mFd(fd), mBuffer(1 << 20)
    {
        setp(mBuffer.data(), mBuffer.data() + mBuffer.size());
    }
    int error() const { return mError; }

protected:
    int_type overflow(int_type c) override
    {
        if (!flushBuffer()) return traits_type::eof();
        if (!traits_type::eq_int_type(c, traits_type::eof())) {
            *pptr() = traits_type::to_char_type(c);
            pbump(1);
        }
        return traits_type::not_eof(c);
    }
    int sync() override { return flushBuffer() ? 0 : -1; }
    // A block at least as large as the buffer goes to the file as it is, not copied through it.
    std::streamsize xsputn(const char* data, std::streamsize n) override
    {
        if (n < std::streamsize(mBuffer.size())) return std::streambuf::xsputn(data, n);
        if (!flushBuffer() || !writeAll(data, std::size_t(n))) return 0;
        return n;
    }
    // OpenVDB's seekable archives go back to fill in each grid's offsets.
    pos_type seekoff(off_type offset, std::ios_base::seekdir dir, std::ios_base::openmode) override
    {
        if (!flushBuffer()) return pos_type(off_type(-1));
        const int whence = dir == std::ios_base::beg ? SEEK_SET : dir == std::ios_base::cur ? SEEK_CUR : SEEK_END;
        const off_t at = ::lseek(mFd, static_cast<off_t>(offset), whence);
        return pos_type(off_type(at));
    }
    pos_type seekpos(pos_type position, std::ios_base::openmode which) override
    {
        return seekoff(off_type(position), std::ios_base::beg, which);
    }

private:
    bool flushBuffer()
    {
        const bool written = writeAll(pbase(), static_cast<std::size_t>(pptr() - pbase()));
        setp(mBuffer.data(), mBuffer.data() + mBuffer.size());
        return written;
    }
    bool writeAll(const char* data, std::size_t left)
    {
        while (left > 0 && mError == 0) {
            const ssize_t n = ::write(mFd, data, left);
            if (n < 0 && errno == EINTR) continue;
            if (n <= 0) {
                mError = n < 0 ? errno : EIO;
                break;
            }
            data += n, left -= static_cast<std::size_t>(n);
            startWriteBack(static_cast<std::size_t>(n));
        }
        return mError == 0;
    }
    // Asks the kernel to start writing every few MiB out as they are written, so the fsync at the
    // end waits for the last few rather than the whole file (Linux; elsewhere, nothing).
    void startWriteBack(std::size_t bytes)
    {
#ifdef SYNC_FILE_RANGE_WRITE
        mUnsynced += bytes;
        if (mUnsynced < kWriteBackBytes) return;
        const off_t end = ::lseek(mFd, 0, SEEK_CUR);
        if (end > 0) ::sync_file_range(mFd, 0, end, SYNC_FILE_RANGE_WRITE);
        mUnsynced = 0;
#else
        (void)bytes;
#endif
    }

    static constexpr std::size_t kWriteBackBytes = std::size_t(8) << 20;
    std::size_t mUnsynced = 0;

    int mFd;
    std::vector<char> mBuffer;
    int mError = 0;
};

// The temporaries being written, for removeTemporariesInProgress(): fixed storage and atomics
// only, so a signal handler can read them.
constexpr std::size_t kSlots = 16, kPathBytes = 4096;
struct TemporarySlot {
    std::atomic<int> state{0};  // 0 free, 1 being filled, 2 holds a path
    char path[kPathBytes];
};
std::array<TemporarySlot, kSlots> gTemporaries;

std::string reason(int error) { return std::strerror(error != 0 ? error : EIO); }

// fsync of a folder makes a rename durable; some filesystems refuse it, which loses nothing.
void syncFolder(const std::filesystem::path& folder)
{
    const int fd = ::open(folder.empty() ? "." : folder.c_str(), O_RDONLY | O_DIRECTORY);
    if (fd < 0) return;
    ::fsync(fd);
    ::close(fd);
}

}  // namespace

class TemporaryRegistration {
public:
    explicit TemporaryRegistration(const std::string& path)
    {
        if (path.size() >= kPathBytes) return;
        for (TemporarySlot& slot : gTemporaries) {
            int expected = 0;
            if (!slot.state.compare_exchange_strong(expected, 1)) continue;
            std::memcpy(slot.path, path.c_str(), path.size() + 1);
            slot.state.store(2);
            mSlot = &slot;
            return;
        }
    }
    ~TemporaryRegistration()
    {
        if (mSlot) mSlot->state.store(0);
    }
    TemporaryRegistration(const TemporaryRegistration&) = delete;
    TemporaryRegistration& operator=(const TemporaryRegistration&) = delete;

private:
    TemporarySlot* mSlot = nullptr;
};

std::filesystem::path temporaryPathFor(const std::filesystem::path& path)
{
    std::string name(1, '.');  // appended, not "." + …: g++ 12 warns falsely (-Wrestrict) on that
    name += path.filename().string();
    name += ".tmp-";
    name += std::to_string(::getpid());
    return path.parent_path() / name;
}

bool isTemporaryName(std::string_view name)
{
    const std::size_t at = name.rfind(".tmp-");
    if (name.size() < 2 || name[0] != '.' || at == std::string_view::npos || at + 5 == name.size()) return false;
    for (std::size_t i = at + 5; i < name.size(); ++i)
        if (name[i] < '0' || name[i] > '9') return false;
    return true;
}

void removeTemporariesInProgress() noexcept
{
    for (TemporarySlot& slot : gTemporaries)
        if (slot.state.load() == 2) ::unlink(slot.path);
}

void reportFileSizeLimitAsError() { std::signal(SIGXFSZ, SIG_IGN); }

StagedFile::StagedFile(const std::filesystem::path& path, const std::function<void(std::ostream&)>& write)
    : mPath(path), mTemporary(temporaryPathFor(path))
{
    // A pattern may put the frame number in a folder name (shot/####/smoke.vdb): make the folder.
    if (!path.parent_path().empty()) {
        std::error_code ec;
        std::filesystem::create_directories(path.parent_path(), ec);
        if (ec) throw RuntimeError(path.parent_path().string() + ": cannot create the folder: " + ec.message());
    }
    auto registration = std::make_unique<TemporaryRegistration>(mTemporary.string());
    const int fd = ::open(mTemporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) throw RuntimeError(path.string() + ": cannot write: " + reason(errno));
    int error = 0;
    FileDescriptorBuffer buffer(fd);
    try {
        std::ostream stream(&buffer);
        write(stream);
        stream.flush();
        error = buffer.error();
        if (error == 0 && !stream) error = EIO;
        if (error == 0 && ::fsync(fd) != 0) error = errno;
    } catch (...) {
        ::close(fd);
        ::unlink(mTemporary.c_str());
        // A writer that gave up because the stream failed reports the system's reason, not its own.
        if (buffer.error() != 0) throw RuntimeError(path.string() + ": cannot write: " + reason(buffer.error()));
        throw;
    }
    // NFS may report a failed write only here; EINTR still closes the descriptor on Linux.
    if (::close(fd) != 0 && errno != EINTR && error == 0) error = errno;
    if (error != 0) {
        ::unlink(mTemporary.c_str());
        throw RuntimeError(path.string() + ": cannot write: " + reason(error));
    }
    mRegistration = std::move(registration);
}

StagedFile::~StagedFile()
{
    if (mRegistration) ::unlink(mTemporary.c_str());
}

void StagedFile::commit()
{
    if (!mRegistration) return;
    if (::rename(mTemporary.c_str(), mPath.c_str()) != 0) {
        const int error = errno;
        throw RuntimeError(mPath.string() + ": cannot rename the finished file into place: " + reason(error));
    }
    mRegistration.reset();
    syncFolder(mPath.parent_path());
}

void writeFileAtomically(const std::filesystem::path& path, const std::function<void(std::ostream&)>& write)
{
    StagedFile(path, write).commit();
}

}  // namespace windfx
