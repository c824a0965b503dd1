#pragma once
// Files that appear whole or not at all. The bytes go to a hidden temporary in the destination
// folder (".NAME.tmp-PID"), are forced to disk, and the temporary is renamed over NAME, then the
// folder is synced: whatever kills the process, NAME is the old file, the new one, or absent.
// Every write is checked, so a full disk, a quota, a file-size limit or a lost permission is an
// error naming the file and the system's reason, never a silently truncated file.
#include <filesystem>
#include <functional>
#include <ostream>
#include <string_view>

namespace windfx {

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
