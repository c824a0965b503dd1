#pragma once
// Progress of a run on stderr: a line rewritten in place on a terminal, plain log lines
// otherwise (farm logs), nothing with --quiet.
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>

namespace windfx::cli {

class Progress {
public:
    Progress(std::int64_t totalFrames, bool quiet);
    /// Ends an open progress line, so an error that stops the run starts a line of its own.
    ~Progress() { finish(); }
    Progress(const Progress&) = delete;
    Progress& operator=(const Progress&) = delete;
    /// Reports that `done` of the total frames are finished; `substeps` says how many steps each
    /// particle kind took in the frame ("smoke:4 dust:6").
    void frame(std::int64_t done, std::int64_t frame, std::size_t particles, const std::string& substeps);
    void finish();

private:
    std::int64_t mTotal;
    bool mQuiet;
    bool mTerminal;
    bool mLineOpen = false;
    std::chrono::steady_clock::time_point mStart;
};

}  // namespace windfx::cli
