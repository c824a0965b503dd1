#include "core/mapped_allocator.h"

#include <sys/mman.h>

#include <atomic>

namespace windfx {

namespace {
std::atomic<std::size_t> gMapped{0};
}

void* mapBlock(std::size_t bytes)
{
    void* block = mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (block == MAP_FAILED) throw std::bad_alloc();
    gMapped.fetch_add(bytes, std::memory_order_relaxed);
    return block;
}

void unmapBlock(void* block, std::size_t bytes) noexcept
{
    munmap(block, bytes);
    gMapped.fetch_sub(bytes, std::memory_order_relaxed);
}

std::size_t mappedBytes() noexcept { return gMapped.load(std::memory_order_relaxed); }

}  // namespace windfx
