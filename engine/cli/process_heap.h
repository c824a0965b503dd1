#pragma once
// How the commands that write frames use glibc's heap.

namespace windfx::cli {

/// A run frees and allocates the same large blocks every frame (the frame's copy, the writer's
/// layout and page buffers), a merge the parts' columns and then the writer's. glibc maps each
/// block over 128 KiB afresh and unmaps it when freed, so every frame paid a page fault per 4 KiB
/// of them (5·10⁵ faults, 0.8 s of the 4.2 s simulation of `run smoke --particle-scale 16`). Blocks
/// up to 32 MiB (a column of 8·10⁶ particles; glibc's largest threshold) come from the heap after
/// this, and freed memory stays there for the next block. The peak resident memory rises a little,
/// the heap being less tidy: 189 against 182 bytes a particle at 4·10⁶ for a run 11-12 % shorter,
/// 147 against 145 MB for a merge 7 ms shorter (docs/PERFORMANCE.md). The particle columns are
/// mapped on their own since (core/mapped_allocator.h); what is left here, the writer's page
/// buffers and the layout's scratch, still makes a run 7 % shorter kept, for 5 bytes a particle.
/// `run --low-memory` does not keep them.
void keepLargeBlocksInTheHeap();

}  // namespace windfx::cli
