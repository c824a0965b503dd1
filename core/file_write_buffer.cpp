#include "core/file_write_buffer.h"

#include <fcntl.h>
#include <sys/vfs.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <future>
#include <mutex>
#include <new>
#include <system_error>

namespace windfx {

namespace {

// O_DIRECT's alignment of offsets, lengths and memory: the page size covers every logical block
// size a disk reports (512 or 4096 bytes).
constexpr std::size_t kAlign = 4096;
constexpr std::size_t kBufferBytes = std::size_t(4) << 20;

// statfs(2) magic numbers of the local disk filesystems written directly.
constexpr long kExt4 = 0xEF53, kXfs = 0x58465342, kBtrfs = 0x9123683E;

void setDirect(int fd, bool on)
{
#ifdef O_DIRECT
    const int flags = ::fcntl(fd, F_GETFL);
    if (flags >= 0) ::fcntl(fd, F_SETFL, on ? flags | O_DIRECT : flags & ~O_DIRECT);
#else
    (void)fd, (void)on;
#endif
}

// Blocks kept for the next file, so that each file does not fault two fresh 4 MiB blocks in, page
// by page (a quarter of a run's page faults were the stream's): a run's writer writes its files
// one after the other, two blocks each.
class BlockPool {
public:
    ~BlockPool()
    {
        for (char* block : mFree) std::free(block);
    }
    char* take()
    {
        {
            const std::lock_guard<std::mutex> lock(mMutex);
            if (!mFree.empty()) {
                char* block = mFree.back();
                mFree.pop_back();
                return block;
            }
        }
        char* block = static_cast<char*>(std::aligned_alloc(kAlign, kBufferBytes));
        if (!block) throw std::bad_alloc();
        return block;
    }
    void give(char* block)
    {
        {
            const std::lock_guard<std::mutex> lock(mMutex);
            if (mFree.size() < kKept) {
                mFree.push_back(block);
                return;
            }
        }
        std::free(block);
    }

private:
    static constexpr std::size_t kKept = 2;
    std::mutex mMutex;
    std::vector<char*> mFree;
};

BlockPool& blockPool()
{
    static BlockPool pool;
    return pool;
}

// WINDFX_DIRECT_WRITES=off writes every file through the page cache (a file system that serves
// O_DIRECT badly, or frames to be played back from memory at once); unset or "auto", the file
// system decides.
bool directAllowed()
{
    const char* wanted = std::getenv("WINDFX_DIRECT_WRITES");
    if (!wanted || !*wanted || std::strcmp(wanted, "auto") == 0) return true;
    if (std::strcmp(wanted, "off") == 0) return false;
    static std::once_flag warned;
    std::call_once(warned, [wanted] {
        std::fprintf(stderr, "windfx: WINDFX_DIRECT_WRITES=%s is neither \"off\" nor \"auto\"; using auto\n", wanted);
    });
    return true;
}

bool directIsWorthIt(const std::filesystem::path& path)
{
    if (!directAllowed()) return false;
    struct statfs fs {};
    const std::filesystem::path folder = path.has_parent_path() ? path.parent_path() : ".";
    if (::statfs(folder.c_str(), &fs) != 0) return false;
    const long type = static_cast<long>(fs.f_type);
    return type == kExt4 || type == kXfs || type == kBtrfs;
}

}  // namespace

int openForWriting(const std::filesystem::path& path, bool& direct)
{
    const int flags = O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC;
    direct = false;
#ifdef O_DIRECT
    if (directIsWorthIt(path)) {
        const int fd = ::open(path.c_str(), flags | O_DIRECT, 0644);
        if (fd >= 0) {
            direct = true;
            return fd;
        }
        if (errno != EINVAL) return -1;
    }
#endif
    return ::open(path.c_str(), flags, 0644);
}

// pwrite until every byte is written. A filesystem (or a file-size limit cutting a block short)
// that refuses a direct write turns the descriptor to the page cache for the rest, where the limit
// reports EFBIG.
FileWriteBuffer::Written FileWriteBuffer::writeAll(int fd, const char* data, std::size_t n, off_t at, bool direct)
{
    Written w{0, direct};
    while (n > 0) {
        const ssize_t k = ::pwrite(fd, data, n, at);
        if (k < 0 && errno == EINTR) continue;
        if (k < 0 && errno == EINVAL && w.direct) {
            setDirect(fd, false);
            w.direct = false;
            continue;
        }
        if (k <= 0) {
            w.error = k < 0 ? errno : EIO;
            break;
        }
        data += k, n -= std::size_t(k), at += k;
    }
    return w;
}

void FileWriteBuffer::ReturnBlock::operator()(char* p) const { blockPool().give(p); }

FileWriteBuffer::FileWriteBuffer(int fd, bool direct) : mFd(fd), mDirect(direct), mBuffer(blockPool().take())
{
    setp(mBuffer.get(), mBuffer.get() + kBufferBytes);
}

FileWriteBuffer::~FileWriteBuffer() { finishWrites(); }

off_t FileWriteBuffer::position() const
{
    if (mPatching) return mPatch.at + off_t(mPatch.bytes.size());
    return mBase + off_t(pptr() - pbase());
}

void FileWriteBuffer::noteEnd()
{
    if (!mPatching) mEnd = std::max(mEnd, mBase + off_t(pptr() - pbase()));
}

FileWriteBuffer::int_type FileWriteBuffer::overflow(int_type c)
{
    if (mError != 0) return traits_type::eof();
    if (traits_type::eq_int_type(c, traits_type::eof())) return traits_type::not_eof(c);
    const char byte = traits_type::to_char_type(c);
    return put(&byte, 1) ? c : traits_type::eof();
}

std::streamsize FileWriteBuffer::xsputn(const char* data, std::streamsize n)
{
    if (n <= 0) return 0;
    return put(data, std::size_t(n)) ? n : 0;
}

bool FileWriteBuffer::put(const char* data, std::size_t n)
{
    if (mError != 0) return false;
    if (mPatching) {
        mPatch.bytes.insert(mPatch.bytes.end(), data, data + n);
        return true;
    }
    while (n > 0) {
        if (pptr() == epptr() && !writeFullBuffer()) return false;
        const std::size_t room = std::size_t(epptr() - pptr()), k = std::min(n, room);
        std::memcpy(pptr(), data, k);
        pbump(int(k));
        data += k, n -= k;
    }
    return true;
}

bool FileWriteBuffer::writeFullBuffer()
{
    noteEnd();
    // The full block goes to the disk on its own thread while the stream fills the other one.
    if (!finishInFlight()) return false;
    if (!mSpare) mSpare.reset(blockPool().take());
    std::swap(mBuffer, mSpare);
    auto write = [fd = mFd, data = mSpare.get(), at = mBase, direct = mDirect] {
        const Written w = writeAll(fd, data, kBufferBytes, at, direct);
#ifdef SYNC_FILE_RANGE_WRITE
        // Through the page cache: the disk starts on it now, so the fsync waits for the last few.
        if (!w.direct && w.error == 0) ::sync_file_range(fd, at, off_t(kBufferBytes), SYNC_FILE_RANGE_WRITE);
#endif
        return w;
    };
    try {
        mInFlight = std::async(std::launch::async, write);
    } catch (const std::system_error&) {  // no thread to be had: written here and now
        if (!writeAt(mSpare.get(), kBufferBytes, mBase)) return false;
    }
    mBase += off_t(kBufferBytes);
    setp(mBuffer.get(), mBuffer.get() + kBufferBytes);
    return true;
}

bool FileWriteBuffer::writeAt(const char* data, std::size_t n, off_t at)
{
    if (mError != 0) return false;
    const Written w = writeAll(mFd, data, n, at, mDirect);
    mDirect = w.direct, mError = w.error;
    return mError == 0;
}

bool FileWriteBuffer::finishInFlight()
{
    if (!mInFlight.valid()) return mError == 0;
    const Written w = mInFlight.get();
    mDirect = mDirect && w.direct;
    if (mError == 0) mError = w.error;
    return mError == 0;
}

void FileWriteBuffer::finishWrites() noexcept
{
    try {
        finishInFlight();
    } catch (...) {  // the write is failing already
    }
}

bool FileWriteBuffer::endPatch()
{
    if (!mPatching) return true;
    mPatching = false;
    Patch patch = std::move(mPatch);
    mPatch = Patch{};
    // The part behind the buffer waits for sync(); the part from the buffer on is written there, in
    // order with what follows.
    const std::size_t behind = std::size_t(std::clamp<off_t>(mBase - patch.at, 0, off_t(patch.bytes.size())));
    setp(mBuffer.get(), mBuffer.get() + kBufferBytes);
    if (behind < patch.bytes.size()) {
        pbump(int(patch.at + off_t(behind) - mBase));
        if (!put(patch.bytes.data() + behind, patch.bytes.size() - behind)) return false;
        noteEnd();
    }
    if (behind > 0) {
        patch.bytes.resize(behind);
        mPatches.push_back(std::move(patch));
    }
    return true;
}

bool FileWriteBuffer::seekTo(off_t target)
{
    if (!endPatch()) return false;
    noteEnd();
    if (target < 0 || target > mEnd) return false;
    if (target >= mBase) {
        setp(mBuffer.get(), mBuffer.get() + kBufferBytes);
        pbump(int(target - mBase));
    } else {
        mPatching = true;
        mPatch.at = target;
        setp(nullptr, nullptr);  // every byte through put()
    }
    return true;
}

FileWriteBuffer::pos_type FileWriteBuffer::seekoff(off_type offset, std::ios_base::seekdir dir, std::ios_base::openmode)
{
    const off_t here = position();
    if (dir == std::ios_base::cur && offset == 0) return pos_type(off_type(here));  // tellp
    if (!endPatch()) return pos_type(off_type(-1));  // a write behind may have run past the end
    noteEnd();
    const off_t target = dir == std::ios_base::beg   ? off_t(offset)
                         : dir == std::ios_base::cur ? here + off_t(offset)
                                                     : mEnd + off_t(offset);
    if (!seekTo(target)) return pos_type(off_type(-1));
    return pos_type(off_type(target));
}

FileWriteBuffer::pos_type FileWriteBuffer::seekpos(pos_type position, std::ios_base::openmode which)
{
    return seekoff(off_type(position), std::ios_base::beg, which);
}

int FileWriteBuffer::sync()
{
    if (!finishInFlight()) return -1;
    const off_t here = position();
    if (!endPatch()) return -1;
    noteEnd();
    // The buffer's whole blocks directly, then the partial last one and every patch through the
    // page cache.
    const std::size_t valid = std::size_t(mEnd - mBase);
    const std::size_t whole = mDirect ? valid / kAlign * kAlign : valid;
    if (!writeAt(mBuffer.get(), whole, mBase)) return -1;
    const bool direct = mDirect;
    if (direct && (whole < valid || !mPatches.empty())) setDirect(mFd, false);
    bool written = writeAt(mBuffer.get() + whole, valid - whole, mBase + off_t(whole));
    for (const Patch& p : mPatches) written = written && writeAt(p.bytes.data(), p.bytes.size(), p.at);
    mPatches.clear();
    if (direct && mDirect) setDirect(mFd, true);
    if (!written) return -1;
    // Keep the partial block: later bytes complete it, and it is written again whole.
    std::memmove(mBuffer.get(), mBuffer.get() + whole, valid - whole);
    mBase += off_t(whole);
    setp(mBuffer.get(), mBuffer.get() + kBufferBytes);
    return seekTo(here) ? 0 : -1;
}

}  // namespace windfx
