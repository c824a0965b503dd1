#pragma once
// An allocator for large arrays that live long and grow, such as particle columns. A block of at
// least kMappedBytes is mapped from the kernel on its own and unmapped when freed: its pages go
// back at once, and it never leaves a hole in the heap. Through the heap, the columns of a growing
// run (each one freed when it grows, or when the writer has read a frame's copy) left holes too
// small for the next, larger columns: a third of the peak of `windfx run smoke --particle-scale
// 160` was the heap's free memory. Only the pages a block's elements touch are resident, so room
// reserved for growth costs nothing until it is used. Smaller blocks come from the heap as usual.
#include <cstddef>
#include <new>
#include <vector>

namespace windfx {

/// Blocks this large or larger are mapped: a few pages, well above the heap's small blocks and
/// well below a column of any cohort worth measuring.
inline constexpr std::size_t kMappedBytes = std::size_t(64) << 10;

/// A mapping of at least `bytes` (rounded up to whole pages), or throws std::bad_alloc.
void* mapBlock(std::size_t bytes);
/// Gives back a block from mapBlock of the same size.
void unmapBlock(void* block, std::size_t bytes) noexcept;
/// The bytes mapped by mapBlock and not yet given back (for the memory benchmark's breakdown).
std::size_t mappedBytes() noexcept;

template <class T>
struct MappedAllocator {
    using value_type = T;

    MappedAllocator() = default;
    template <class U>
    constexpr MappedAllocator(const MappedAllocator<U>&) noexcept
    {
    }

    T* allocate(std::size_t n)
    {
        const std::size_t bytes = n * sizeof(T);
        if (bytes >= kMappedBytes) return static_cast<T*>(mapBlock(bytes));
        return static_cast<T*>(::operator new (bytes, std::align_val_t{alignof(T)}));
    }
    void deallocate(T* p, std::size_t n) noexcept
    {
        const std::size_t bytes = n * sizeof(T);
        if (bytes >= kMappedBytes)
            unmapBlock(p, bytes);
        else
            ::operator delete (p, bytes, std::align_val_t{alignof(T)});
    }

    template <class U>
    friend constexpr bool operator==(const MappedAllocator&, const MappedAllocator<U>&) noexcept
    {
        return true;
    }
};

/// A long-lived array of one attribute (a particle set's, a frame's): mapped on its own once large.
template <class T>
using Column = std::vector<T, MappedAllocator<T>>;

}  // namespace windfx
