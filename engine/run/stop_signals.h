#pragma once
// SIGINT and SIGTERM during a run: the first asks the run to stop after the frame in hand, whose
// files are then finished, so the cache stays whole and resumable; a second stops the process at
// once, removing the temporaries of the writes in progress (nothing half-written is left).
namespace windfx {

class StopSignals {
public:
    StopSignals();   // installs the handlers
    ~StopSignals();  // puts the previous ones back
    StopSignals(const StopSignals&) = delete;
    StopSignals& operator=(const StopSignals&) = delete;

    /// The first signal received, or 0.
    int received() const;
};

/// "interrupt" for SIGINT, "terminate" for SIGTERM.
const char* stopSignalName(int signal);

}  // namespace windfx
