#include "engine/cli/progress.h"

#include <unistd.h>

namespace windfx::cli {

Progress::Progress(std::int64_t totalFrames, bool quiet)
    : mTotal(totalFrames),
      mQuiet(quiet),
      mTerminal(::isatty(STDERR_FILENO) == 1),
      mStart(std::chrono::steady_clock::now())
{
}

void Progress::frame(std::int64_t done, std::int64_t frame, std::size_t particles, const std::string& substeps)
{
    if (mQuiet) return;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - mStart).count();
    const double rate = elapsed > 0 ? static_cast<double>(done) / elapsed : 0.0;
    const double eta = rate > 0 ? static_cast<double>(mTotal - done) / rate : 0.0;
    std::fprintf(stderr, "%sframe %lld (%lld/%lld)  %zu particles  substeps %s  %.1f frames/s  ETA %.0f s%s",
                 mTerminal ? "\r\033[K" : "", static_cast<long long>(frame), static_cast<long long>(done),
                 static_cast<long long>(mTotal), particles, substeps.c_str(), rate, eta, mTerminal ? "" : "\n");
    std::fflush(stderr);
    mLineOpen = mTerminal;
}

void Progress::finish()
{
    if (mLineOpen) std::fputc('\n', stderr);
    mLineOpen = false;
}

}  // namespace windfx::cli
