#pragma once
// Files that appear whole or not at all. The bytes go to a hidden temporary in the destination
// folder (".NAME.tmp-PID"), are forced to disk, and the temporary is renamed over NAME, then the
// folder is synced: whatever kills the process, NAME is the old file, the new one, or absent.
// Every write is checked, so a full disk, a quota, a file-size limit or a lost permission is an
// error naming the file and the system's reason, never a silently truncated file.
#include <filesystem>
#include <functional>
#include <memory>
#include <ostream>
#include <string_view>

namespace windfx {

class TemporaryRegistration;

/// A file written now and put in place later: the constructor writes the bytes to the hidden
/// temporary and forces them to disk (throwing as writeFileAtomically does); commit() renames it
/// over the path; destroyed uncommitted, it removes the temporary. For a file that may not appear
/// before others are whole (the resume state after its frame's files) but whose data must be
/// written while it is still at hand.
class StagedFile {
public:
    StagedFile(const std::filesystem::path& path, const std::function<void(std::ostream&)>& write);
    ~StagedFile();
    StagedFile(const StagedFile&) = delete;
    StagedFile& operator=(const StagedFile&) = delete;

    /// Throws RuntimeError when the rename fails (the temporary is then removed by the destructor).
    void commit();

private:
    std::filesystem::path mPath, mTemporary;
    std::unique_ptr<TemporaryRegistration> mRegistration;  // held until committed or removed
};

/// Calls `write` with a stream onto the temporary, then renames it into place. Throws
/// RuntimeError ("PATH: cannot write: No space left on device") on any failure, after removing
/// the temporary; an exception from `write` itself is passed on, also after removing it.
void writeFileAtomically(const std::filesystem::path& path, const std::function<void(std::ostream&)>& write);

/// The hidden temporary name a file is written under before the rename.
std::filesystem::path temporaryPathFor(const std::filesystem::path& path);

/// Whether a file name is such a temporary (of any process).
bool isTemporaryName(std::string_view filename);

/// Removes the temporaries of the writes in progress in this process. Async-signal-safe: for a
/// handler that must stop the process at once (a second Ctrl-C).
void removeTemporariesInProgress() noexcept;

/// Makes a write that would exceed the process's file-size limit (RLIMIT_FSIZE) fail with EFBIG
/// instead of killing the process with SIGXFSZ, so it is reported like a full disk.
void reportFileSizeLimitAsError();

}  // namespace windfx
