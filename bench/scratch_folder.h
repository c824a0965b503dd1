#pragma once
// A folder of its own under the temporary directory ($TMPDIR, else /tmp) for a benchmark's files,
// removed with everything in it.
#include <unistd.h>

#include <filesystem>
#include <string>

namespace windfx::bench {

class ScratchFolder {
public:
    explicit ScratchFolder(const std::string& name)
        : mPath(std::filesystem::temp_directory_path() / ("windfx-" + name + "-" + std::to_string(::getpid())))
    {
        std::filesystem::create_directories(mPath);
    }
    ~ScratchFolder()
    {
        std::error_code ignored;
        std::filesystem::remove_all(mPath, ignored);
    }
    ScratchFolder(const ScratchFolder&) = delete;
    ScratchFolder& operator=(const ScratchFolder&) = delete;

    const std::filesystem::path& path() const { return mPath; }

private:
    std::filesystem::path mPath;
};

}  // namespace windfx::bench
