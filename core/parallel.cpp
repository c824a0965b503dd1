#include "core/parallel.h"

namespace windfx {

namespace {
thread_local bool tSerial = false;
}

bool parallelEnabled() { return !tSerial; }

SerialScope::SerialScope() : mPrevious(tSerial) { tSerial = true; }
SerialScope::~SerialScope() { tSerial = mPrevious; }

}  // namespace windfx
