#pragma once
// The stream buffer every atomic write goes through (atomic_file.h). On a local disk filesystem
// (ext4, XFS, Btrfs) the file is written with O_DIRECT: the bytes go from this buffer to the disk,
// not copied into the page cache first. That copy was a fifth of the frame writer's thread in a
// run (`perf` of `windfx run smoke --particle-scale 16`), and the cached pages of every frame also
// crowded out the simulation's memory. Anywhere else (tmpfs refuses O_DIRECT; NFS and cluster
// filesystems serve it with a round trip per write) the bytes go through the page cache as before,
// with writeback started every few MiB so the final fsync waits only for the last ones.
//
// O_DIRECT writes whole aligned blocks from aligned memory, so the stream is cut into 4 MiB
// blocks, each written on a thread of its own while the stream fills the next (a direct write
// returns when the disk has the bytes, and the frame writer should not wait for that); the file's
// last partial block, and any bytes written again behind the block being
// filled (OpenVDB going back to fill in a grid's offsets, the frame writer its page headers), are
// written through the page cache when the stream is flushed, which the kernel keeps coherent with
// the direct writes. A seek beyond the end is refused. Every failed write remembers its errno, so
// the caller can say why ("No space left on device", "File too large").
#include <sys/types.h>

#include <cstddef>
#include <filesystem>
#include <future>
#include <memory>
#include <streambuf>
#include <vector>

namespace windfx {

/// Opens `path` for writing (created, truncated, close-on-exec), with O_DIRECT where the
/// filesystem is a local disk one that takes it and WINDFX_DIRECT_WRITES is not "off"; `direct`
/// says which. Returns −1 with errno set on failure, as open(2).
int openForWriting(const std::filesystem::path& path, bool& direct);

class FileWriteBuffer final : public std::streambuf {
public:
    /// `fd` is open for writing at offset 0 of an empty file; `direct`: with O_DIRECT.
    FileWriteBuffer(int fd, bool direct);
    ~FileWriteBuffer() override;
    FileWriteBuffer(const FileWriteBuffer&) = delete;
    FileWriteBuffer& operator=(const FileWriteBuffer&) = delete;

    /// The errno of the first failed write, 0 while none failed.
    int error() const { return mError; }
    /// Whether the blocks still go to the disk directly (a filesystem that refuses a direct write
    /// turns the rest of the file to the page cache).
    bool direct() const { return mDirect; }
    /// Waits for the block being written, before the descriptor is synced or closed (the
    /// destructor waits too).
    void finishWrites() noexcept;

protected:
    int_type overflow(int_type c) override;
    std::streamsize xsputn(const char* data, std::streamsize n) override;
    /// Writes everything: the blocks, the last partial one and the bytes written behind.
    int sync() override;
    pos_type seekoff(off_type offset, std::ios_base::seekdir dir, std::ios_base::openmode which) override;
    pos_type seekpos(pos_type position, std::ios_base::openmode which) override;

private:
    /// What a write came to.
    struct Written {
        int error = 0;        // errno, 0 when every byte was written
        bool direct = false;  // whether the descriptor still writes directly
    };
    struct Patch {
        off_t at = 0;
        std::vector<char> bytes;
    };
    struct ReturnBlock {  // back to the blocks kept for the next file
        void operator()(char* p) const;
    };

    off_t position() const;
    void noteEnd();
    bool seekTo(off_t target);
    bool endPatch();
    bool put(const char* data, std::size_t n);
    bool writeFullBuffer();
    /// pwrite until every byte is written, from any thread (it touches no member).
    static Written writeAll(int fd, const char* data, std::size_t n, off_t at, bool direct);
    bool writeAt(const char* data, std::size_t n, off_t at);
    bool finishInFlight();

    int mFd;
    bool mDirect;
    int mError = 0;
    std::unique_ptr<char, ReturnBlock> mBuffer, mSpare;  // the block being filled; the one being written
    std::future<Written> mInFlight;                      // the write of mSpare
    off_t mBase = 0;                                     // the file offset of the buffer's first byte (block-aligned)
    off_t mEnd = 0;                                      // the file's size so far
    // Writing behind the buffer: the bytes go to mPatch, at mPatch.at, until the next seek.
    bool mPatching = false;
    Patch mPatch;
    std::vector<Patch> mPatches;  // in the order written, for sync()
};

}  // namespace windfx
