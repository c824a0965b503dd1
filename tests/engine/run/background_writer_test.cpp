#include "engine/run/background_writer.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include "core/errors.h"

namespace windfx {
namespace {

TEST(BackgroundWriter, RunsJobsInOrderOneAtATime)
{
    std::atomic<int> running{0}, most{0};
    std::vector<int> order;
    {
        BackgroundWriter writer;
        for (int i = 0; i < 20; ++i) {
            writer.submit([&, i] {
                most = std::max(most.load(), ++running);
                std::this_thread::sleep_for(std::chrono::milliseconds(2));
                order.push_back(i);
                --running;
            });
        }
        writer.finish();
    }
    EXPECT_EQ(most.load(), 1);
    std::vector<int> expected(20);
    for (int i = 0; i < 20; ++i) expected[i] = i;
    EXPECT_EQ(order, expected);
}

TEST(BackgroundWriter, TheCallerGoesOnWhileAJobRuns)
{
    BackgroundWriter writer;
    std::atomic<bool> release{false}, done{false};
    writer.submit([&] {
        while (!release) std::this_thread::yield();
        done = true;
    });
    EXPECT_FALSE(done.load()) << "submit() returned before the job finished";
    release = true;
    writer.wait();
    EXPECT_TRUE(done.load());
    writer.finish();
}

TEST(BackgroundWriter, AJobsErrorIsThrownByTheNextWaitAndOnlyOnce)
{
    BackgroundWriter writer;
    writer.submit([] { throw RuntimeError("disk full"); });
    try {
        writer.wait();
        ADD_FAILURE() << "the error was lost";
    } catch (const RuntimeError& e) {
        EXPECT_STREQ(e.what(), "disk full");
    }
    EXPECT_NO_THROW(writer.wait());
    int ran = 0;
    writer.submit([&] { ++ran; });
    writer.finish();
    EXPECT_EQ(ran, 1);
}

// A job that has released its input goes on with its tail (the flush) while the caller reuses
// the input and queues the next job, which starts only when the tail has ended.
TEST(BackgroundWriter, AReleasedJobsTailRunsWhileTheNextIsQueued)
{
    BackgroundWriter writer;
    std::atomic<bool> finishTail{false}, tailDone{false}, secondStarted{false};
    std::atomic<bool> secondSawTail{false};
    writer.submit([&] {
        writer.release();
        while (!finishTail) std::this_thread::yield();
        tailDone = true;
    });
    writer.waitForRelease();  // returns while the first job's tail is still running
    EXPECT_FALSE(tailDone.load());
    writer.submit([&] {
        secondStarted = true;
        secondSawTail = tailDone.load();
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    EXPECT_FALSE(secondStarted.load()) << "the queued job started before the tail ended";
    finishTail = true;
    writer.wait();
    EXPECT_TRUE(secondStarted.load());
    EXPECT_TRUE(secondSawTail.load()) << "the jobs ran out of order";
    writer.finish();
}

// A job that fails in its tail, after releasing, takes the job queued behind it down with it: a
// frame may not appear after one that is missing.
TEST(BackgroundWriter, AJobQueuedBehindAFailedTailIsDropped)
{
    BackgroundWriter writer;
    std::atomic<bool> failTail{false};
    std::atomic<int> ran{0};
    writer.submit([&] {
        writer.release();
        while (!failTail) std::this_thread::yield();
        throw RuntimeError("disk full");
    });
    writer.waitForRelease();
    writer.submit([&] { ++ran; });
    failTail = true;
    EXPECT_THROW(writer.wait(), RuntimeError);
    EXPECT_EQ(ran.load(), 0);
    writer.submit([&] { ++ran; });
    writer.finish();
    EXPECT_EQ(ran.load(), 1) << "a job submitted after the error was reported runs";
}

TEST(BackgroundWriter, DestroyingItWaitsForTheJobInFlight)
{
    std::atomic<bool> done{false};
    {
        BackgroundWriter writer;
        writer.submit([&] {
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
            done = true;
        });
    }
    EXPECT_TRUE(done.load());
}

}  // namespace
}  // namespace windfx
