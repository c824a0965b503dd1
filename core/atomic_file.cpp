#include "core/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "core/errors.h"
#include "core/file_write_buffer.h"

namespace windfx {

namespace {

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
    bool direct = false;
    const int fd = openForWriting(mTemporary, direct);
    if (fd < 0) throw RuntimeError(path.string() + ": cannot write: " + reason(errno));
    int error = 0;
    FileWriteBuffer buffer(fd, direct);
    try {
        std::ostream stream(&buffer);
        write(stream);
        stream.flush();
        buffer.finishWrites();  // a failed stream does not flush: its last block may be on its way still
        error = buffer.error();
        if (error == 0 && !stream) error = EIO;
        if (error == 0 && ::fsync(fd) != 0) error = errno;
    } catch (...) {
        buffer.finishWrites();  // no block may still be on its way to the descriptor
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
