#include "engine/cli/process_heap.h"

#include <malloc.h>

#include <climits>

namespace windfx::cli {

void keepLargeBlocksInTheHeap()
{
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    mallopt(M_TRIM_THRESHOLD, INT_MAX);
}

}  // namespace windfx::cli
