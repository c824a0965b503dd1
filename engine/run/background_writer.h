#pragma once
// Writing frames while the next one simulates. One worker thread runs one job at a time; the
// simulation hands it a frame's copy and goes on. A job tells release() once it no longer reads
// what it was given (the copy, or the lent particles), and goes on with its files' tail — the
// last bytes, fsync, rename, the resume state's commit — while the caller, whose
// waitForRelease() has returned, reuses the copy or advances the particles. So at most one frame
// is in flight, memory stays bounded at one extra copy of the state, and the disk's flush is never
// waited for by the simulation. A job queued behind another's tail starts when it ends, so files
// appear in frame order. A job's error is kept and thrown by the next wait, submit or finish (the
// job queued behind it is dropped), so a full disk stops the run at the next frame.
#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>

namespace windfx {

class BackgroundWriter {
public:
    /// `giveMemoryBack`: after each job, the memory it freed goes back to the system (malloc_trim).
    /// The peak resident memory is then lower (--low-memory: 5-11 % at 4-5·10⁶ particles), and
    /// every frame faults its buffers in afresh (runs 5-13 % longer).
    explicit BackgroundWriter(bool giveMemoryBack = true);
    /// Waits for the jobs in flight; their error, if any, is dropped (an exception is already on
    /// its way when a writer is destroyed without finish()).
    ~BackgroundWriter();
    BackgroundWriter(const BackgroundWriter&) = delete;
    BackgroundWriter& operator=(const BackgroundWriter&) = delete;

    /// Blocks until no job is running or queued; throws the last job's error.
    void wait();
    /// Blocks until the last job submitted has released its input or ended; throws its error.
    void waitForRelease();
    /// waitForRelease(), then queues `job` to run once the job before it has ended.
    void submit(std::function<void()> job);
    /// Called by the running job: it reads its input no more.
    void release();
    /// wait() and stop the worker thread.
    void finish();

    /// Seconds the worker spent in jobs, and the caller spent blocked in wait and waitForRelease,
    /// so far.
    double busySeconds() const;
    double waitedSeconds() const { return mWaited; }

private:
    void run();
    template <class Ready>
    void block(Ready ready);

    mutable std::mutex mMutex;
    std::condition_variable mChanged;
    std::function<void()> mQueued;  // the next job, waiting for the running one to end
    bool mRunning = false;          // a job is running
    bool mReleased = true;          // the last job submitted has released its input
    bool mStopping = false;
    std::exception_ptr mError;
    double mBusySeconds = 0.0, mWaited = 0.0;
    const bool mGiveMemoryBack;
    std::thread mThread;  // last: started once everything above exists
};

}  // namespace windfx
