#include "engine/run/background_writer.h"

#include <pthread.h>
#ifdef __GLIBC__
#include <malloc.h>
#endif

#include <chrono>
#include <csignal>
#include <utility>

namespace windfx {

BackgroundWriter::BackgroundWriter() : mThread([this] { run(); }) {}

BackgroundWriter::~BackgroundWriter()
{
    {
        std::unique_lock lock(mMutex);
        mChanged.wait(lock, [this] { return !mBusy; });
        mStopping = true;
    }
    mChanged.notify_all();
    if (mThread.joinable()) mThread.join();
}

void BackgroundWriter::wait()
{
    const auto start = std::chrono::steady_clock::now();
    std::unique_lock lock(mMutex);
    mChanged.wait(lock, [this] { return !mBusy; });
    mWaited += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (mError) std::rethrow_exception(std::exchange(mError, nullptr));
}

void BackgroundWriter::submit(std::function<void()> job)
{
    wait();
    {
        std::lock_guard lock(mMutex);
        mJob = std::move(job);
        mBusy = true;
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
    for (;;) {
        std::function<void()> job;
        {
            std::unique_lock lock(mMutex);
            mChanged.wait(lock, [this] { return mStopping || mBusy; });
            if (!mBusy) return;  // stopping with nothing to do
            job = std::exchange(mJob, nullptr);
        }
        const auto start = std::chrono::steady_clock::now();
        std::exception_ptr error;
        try {
            job();
        } catch (...) {
            error = std::current_exception();
        }
        job = nullptr;  // the frame's copy is freed before the next one is taken
#ifdef __GLIBC__
        // glibc keeps what a frame freed (the copy, the layout, the pages) as free lists it has
        // touched, resident until reused: give their pages back before the next frame grows.
        malloc_trim(0);
#endif
        {
            std::lock_guard lock(mMutex);
            mBusySeconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
            mError = error;
            mBusy = false;
        }
        mChanged.notify_all();
    }
}

}  // namespace windfx
