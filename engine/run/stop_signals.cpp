#include "engine/run/stop_signals.h"

#include <unistd.h>

#include <atomic>
#include <csignal>

#include "core/atomic_file.h"

namespace windfx {

namespace {

std::atomic<int> gReceived{0};
struct sigaction gPreviousInterrupt, gPreviousTerminate;

void onStopSignal(int signal)
{
    int expected = 0;
    if (gReceived.compare_exchange_strong(expected, signal)) return;
    // A second signal: stop now, by async-signal-safe calls only.
    removeTemporariesInProgress();
    ::_exit(128 + signal);
}

}  // namespace

StopSignals::StopSignals()
{
    gReceived.store(0);
    struct sigaction action {};
    action.sa_handler = onStopSignal;
    sigemptyset(&action.sa_mask);
    action.sa_flags = SA_RESTART;
    sigaction(SIGINT, &action, &gPreviousInterrupt);
    sigaction(SIGTERM, &action, &gPreviousTerminate);
}

StopSignals::~StopSignals()
{
    sigaction(SIGINT, &gPreviousInterrupt, nullptr);
    sigaction(SIGTERM, &gPreviousTerminate, nullptr);
}

int StopSignals::received() const { return gReceived.load(); }

const char* stopSignalName(int signal)
{
    return signal == SIGINT ? "interrupt (SIGINT)" : signal == SIGTERM ? "terminate (SIGTERM)" : "signal";
}

}  // namespace windfx
