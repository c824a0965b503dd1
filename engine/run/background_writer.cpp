#include "engine/run/background_writer.h"

#include <pthread.h>
#include <tbb/task_arena.h>
#ifdef __GLIBC__
#include <malloc.h>
#endif

#include <chrono>
#include <csignal>
#include <utility>

namespace windfx {

BackgroundWriter::BackgroundWriter(bool giveMemoryBack) : mGiveMemoryBack(giveMemoryBack), mThread([this] { run(); }) {}

BackgroundWriter::~BackgroundWriter()
{
    {
        std::unique_lock lock(mMutex);
        mChanged.wait(lock, [this] { return !mRunning && !mQueued; });
        mStopping = true;
    }
    mChanged.notify_all();
    if (mThread.joinable()) mThread.join();
}

template <class Ready>
void BackgroundWriter::block(Ready ready)
{
    const auto start = std::chrono::steady_clock::now();
    std::unique_lock lock(mMutex);
    mChanged.wait(lock, [&] { return mError || ready(); });
    mWaited += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (mError) {
        // Every job still queued is dropped with it; wait for the running one to end.
        mChanged.wait(lock, [this] { return !mRunning; });
        mQueued = nullptr;
        mReleased = true;
        std::rethrow_exception(std::exchange(mError, nullptr));
    }
}

void BackgroundWriter::wait()
{
    block([this] { return !mRunning && !mQueued; });
}

void BackgroundWriter::waitForRelease()
{
    block([this] { return mReleased; });
}

void BackgroundWriter::submit(std::function<void()> job)
{
    waitForRelease();
    {
        std::lock_guard lock(mMutex);
        mQueued = std::move(job);
        mReleased = false;
    }
    mChanged.notify_all();
}

void BackgroundWriter::release()
{
    {
        std::lock_guard lock(mMutex);
        if (!mQueued) mReleased = true;  // the running job is the last one submitted
    }
    mChanged.notify_all();
}

void BackgroundWriter::finish()
{
    wait();
    {
        std::lock_guard lock(mMutex);
        mStopping = true;
    }
    mChanged.notify_all();
    if (mThread.joinable()) mThread.join();
}

double BackgroundWriter::busySeconds() const
{
    std::lock_guard lock(mMutex);
    return mBusySeconds;
}

void BackgroundWriter::run()
{
    // Stop signals are for the main thread (stop_signals.h): here they would only interrupt a
    // write or an fsync and turn a clean stop into an I/O error.
    sigset_t stops;
    sigemptyset(&stops);
    sigaddset(&stops, SIGINT);
    sigaddset(&stops, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &stops, nullptr);
    // The jobs' parallel loops come first for TBB's threads: a frame's writing then takes the
    // cores it can use while the simulation goes on with the rest, rather than leaving the writing's
    // serial end for the simulation to wait on (half the wait of `run smoke --particle-scale 16`, the
    // same wall time; docs/PERFORMANCE.md).
    tbb::task_arena first(tbb::task_arena::automatic, 1, tbb::task_arena::priority::high);
    for (;;) {
        std::function<void()> job;
        {
            std::unique_lock lock(mMutex);
            mChanged.wait(lock, [this] { return mStopping || mQueued; });
            if (!mQueued) return;  // stopping with nothing to do
            job = std::exchange(mQueued, nullptr);
            if (mError) {
                // A job before it failed: its frame must not appear after the missing one.
                mReleased = true;
                lock.unlock();
                mChanged.notify_all();
                continue;
            }
            mRunning = true;
        }
        const auto start = std::chrono::steady_clock::now();
        std::exception_ptr error;
        try {
            first.execute([&] { job(); });
        } catch (...) {
            error = std::current_exception();
        }
        job = nullptr;
#ifdef __GLIBC__
        // glibc keeps what a frame freed (the copy, the layout, the pages) as free lists it has
        // touched, resident until reused. Given back, the next frame faults every page in again.
        if (mGiveMemoryBack) malloc_trim(0);
#endif
        {
            std::lock_guard lock(mMutex);
            mBusySeconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
            if (error) mError = error;
            mRunning = false;
            if (!mQueued) mReleased = true;  // a job that never said so has released its input by its end
        }
        mChanged.notify_all();
    }
}

}  // namespace windfx
