#pragma once
// How the process's heap is set up: once at the start of main(), and for short tasks.
//
// On the farm's virtual machines a page's first touch costs 12 to 16 us (the guest's
// fault and the host's), against a fraction of a microsecond on bare metal.

namespace spindle {

/// Every thread allocates from the one heap, and freed memory stays in it for the next
/// frame: a thread's arena of its own (the frame writer's) would be fresh pages.
void setUpProcessHeap();

/// The next 8 MiB of heap in huge pages where the kernel has them: for a task of a few
/// frames, which touches its heap once (meshes, Embree's builds, the writer's buffers
/// and deflate tables: some 400 fresh pages, 5 ms, in a one-frame task). A long run
/// reuses its heap, where huge pages would only make its resident size coarser, and
/// let it creep by 2 MiB steps.
void adviseHeapForHugePages();

}  // namespace spindle
