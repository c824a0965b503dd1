#pragma once
// Writing frames while the next one simulates. One worker thread runs one job at a time; the
// simulation hands it a frame's copy and goes on. wait() before capturing the next copy keeps
// at most one frame in flight, so memory stays bounded at one extra copy of the state. A job's
// error is kept and thrown by the next wait(), submit() or finish(), so a full disk stops the run
// at the next frame.
#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>

namespace windfx {

class BackgroundWriter {
public:
    BackgroundWriter();
    /// Waits for the job in flight; its error, if any, is dropped (an exception is already on
    /// its way when a writer is destroyed without finish()).
    ~BackgroundWriter();
    BackgroundWriter(const BackgroundWriter&) = delete;
    BackgroundWriter& operator=(const BackgroundWriter&) = delete;

    /// Blocks until no job is in flight; throws the last job's error.
    void wait();
    /// wait(), then starts `job` on the worker thread.
    void submit(std::function<void()> job);
    /// wait() and stop the worker thread.
    void finish();

    /// Seconds the worker spent in jobs, and the caller spent blocked in wait(), so far.
    double busySeconds() const;
    double waitedSeconds() const { return mWaited; }

private:
    void run();

    mutable std::mutex mMutex;
    std::condition_variable mChanged;
    std::function<void()> mJob;
    bool mBusy = false, mStopping = false;
    std::exception_ptr mError;
    double mBusySeconds = 0.0, mWaited = 0.0;
    std::thread mThread;  // last: started once everything above exists
};

}  // namespace windfx
