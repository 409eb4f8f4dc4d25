#include "support/process_heap.h"

#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>

namespace spindle {

void setUpProcessHeap() {
  // Buffers of megabytes come from the heap and stay there when freed, instead of
  // going back to the kernel and coming back as fresh pages (a fault per 4 KiB).
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
  // One heap for all threads: a thread's own arena is a fresh mapping of 4 KiB pages.
  // Threads allocate once per frame, not per ray or pixel, so they do not contend.
  mallopt(M_ARENA_MAX, 1);
}

void adviseHeapForHugePages() {
  // Grow the heap by 8 MiB now (address space, not memory: what a short task of the
  // benchmark scene allocates after its scene, with room) and advise it for transparent
  // huge pages: where the kernel has them, the first touch of each 2 MiB is one fault.
  // The stretch of heap below the first 2 MiB boundary cannot be a huge page; it is
  // taken by a block that is held and never touched, so that allocations start on the
  // boundary. Under a sanitizer's allocator (or any that does not use brk) the break
  // does not move and nothing is done.
  constexpr std::uintptr_t kHugePage = std::uintptr_t{2} << 20;
  constexpr size_t kStretch = size_t{8} << 20;
  mallopt(M_TOP_PAD, static_cast<int>(kStretch));
  void* volatile probe = std::malloc(kStretch / 2);  // volatile: the pair is not elided
  const auto start = reinterpret_cast<std::uintptr_t>(probe);
  std::free(probe);
  mallopt(M_TOP_PAD, 128 << 10);  // glibc's default again for later growth
  const auto top = reinterpret_cast<std::uintptr_t>(sbrk(0));
  if (!probe || start >= top) return;  // not from the heap
  const std::uintptr_t boundary = (start + kHugePage - 1) & ~(kHugePage - 1);
  if (boundary + kHugePage > top) return;
  // The probe came from the heap's top and went back to it: the next block that no freed
  // block fits is carved from there too.
  if (boundary - start > 64) {
    static void* volatile gap;  // held for the process's life; its pages are never touched
    gap = std::malloc(boundary - start - 32);
    (void)gap;
  }
  madvise(reinterpret_cast<void*>(boundary), top - boundary, MADV_HUGEPAGE);  // advice only
}

}  // namespace spindle
