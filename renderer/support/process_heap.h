#pragma once
// How the process's heap is set up, once, at the start of main().

namespace spindle {

/// Every thread allocates from the one heap, whose first 8 MiB are advised for huge
/// pages, and freed memory stays in it for the next frame. On the farm's virtual
/// machines a page's first touch costs 12 to 16 us (the guest's fault and the host's);
/// a one-frame task touched some 600 fresh pages of heap (meshes, Embree's builds, the
/// writer's buffers and its deflate tables in a heap of its own), 8 ms of its 100.
void setUpProcessHeap();

}  // namespace spindle
