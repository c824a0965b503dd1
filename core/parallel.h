#pragma once
// The one parallel-loop idiom of windfx: a range of fixed-size chunks handed to a lambda,
// run by TBB or, with the same lambda, serially (forEachChunk; forEachIndex for a few large
// items, parallelSort for sorts, both with the same serial switch). Nothing else calls TBB's
// loops directly (TaskAhead wraps its task groups). Chunks always start at multiples of the
// chunk size from 0, so which particles share a chunk never depends on the thread count;
// together with per-particle arithmetic that reads only its own particle, results are
// identical whatever the schedule.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <cstddef>
#include <exception>
#include <functional>
#include <memory>

namespace windfx {

/// False while a `SerialScope` is alive: parallel loops then run on the calling thread.
bool parallelEnabled();

/// Runs every parallel loop of this thread serially while it lives (debugging, baselines).
class SerialScope {
public:
    SerialScope();
    ~SerialScope();
    SerialScope(const SerialScope&) = delete;
    SerialScope& operator=(const SerialScope&) = delete;

private:
    bool mPrevious;
};

/// Calls body(begin, end) for consecutive chunks [begin, end) of [0, n), each at most
/// `chunk` long and starting at a multiple of `chunk`.
template <class Body>
void forEachChunk(std::size_t n, std::size_t chunk, const Body& body)
{
    const std::size_t chunks = (n + chunk - 1) / chunk;
    auto run = [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t c = r.begin(); c != r.end(); ++c) {
            const std::size_t begin = c * chunk;
            const std::size_t end = begin + chunk < n ? begin + chunk : n;
            body(begin, end);
        }
    };
    if (parallelEnabled() && chunks > 1) {
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, chunks), run);
    } else {
        run(tbb::blocked_range<std::size_t>(0, chunks));
    }
}

/// Calls body(i) for every i of [first, end), each index a task of its own: for loops over a few
/// large independent items (columns, leaves, files) rather than over particles.
template <class Body>
void forEachIndex(std::size_t first, std::size_t end, const Body& body)
{
    if (parallelEnabled() && end > first + 1) {
        tbb::parallel_for(first, end, [&](std::size_t i) { body(i); });
    } else {
        for (std::size_t i = first; i < end; ++i) body(i);
    }
}

/// Sorts [begin, end) by `less`, in parallel unless a SerialScope is alive. The result is the same
/// on any schedule when `less` is a strict total order on the values (unique keys).
template <class Iterator, class Less>
void parallelSort(Iterator begin, Iterator end, const Less& less)
{
    if (parallelEnabled()) {
        tbb::parallel_sort(begin, end, less);
    } else {
        std::sort(begin, end, less);
    }
}

/// One job run on TBB's threads while its owner goes on (the next batch of a pipeline), or on
/// the owner's thread at once when a SerialScope is alive. One job at a time.
class TaskAhead {
public:
    TaskAhead();
    /// Waits for the job, dropping its exception.
    ~TaskAhead();
    TaskAhead(const TaskAhead&) = delete;
    TaskAhead& operator=(const TaskAhead&) = delete;

    /// Starts `job`; the previous one must have been waited for.
    void run(std::function<void()> job);
    /// Returns once the job is done (helping with it) and throws what it threw.
    void wait();

private:
    struct Group;
    std::unique_ptr<Group> mGroup;
    std::exception_ptr mError;
};

}  // namespace windfx
