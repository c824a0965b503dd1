#include "core/parallel.h"

#include <tbb/task_group.h>

#include <utility>

namespace windfx {

namespace {
thread_local bool tSerial = false;
}

bool parallelEnabled() { return !tSerial; }

SerialScope::SerialScope() : mPrevious(tSerial) { tSerial = true; }
SerialScope::~SerialScope() { tSerial = mPrevious; }

struct TaskAhead::Group {
    tbb::task_group group;
};

TaskAhead::TaskAhead() : mGroup(std::make_unique<Group>()) {}

TaskAhead::~TaskAhead()
{
    try {
        mGroup->group.wait();
    } catch (...) {  // the owner is already unwinding, or never asked
    }
}

void TaskAhead::run(std::function<void()> job)
{
    if (!parallelEnabled()) {
        try {
            job();
        } catch (...) {
            mError = std::current_exception();
        }
        return;
    }
    mGroup->group.run(std::move(job));
}

void TaskAhead::wait()
{
    mGroup->group.wait();
    if (mError) std::rethrow_exception(std::exchange(mError, nullptr));
}

}  // namespace windfx
