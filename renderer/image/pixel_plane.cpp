#include "spindle/image/pixel_plane.h"

#include <sys/mman.h>

#include <cstdint>
#include <mutex>
#include <utility>

#include "spindle/image/cryptomatte_planes.h"
#include "spindle/scene/cryptomatte.h"
#include "spindle/scene/passes.h"

namespace spindle {
namespace {

constexpr size_t kHugePage = size_t{2} << 20;
// Planes from half a huge page up are mapped (a 640x360 Cryptomatte rank, 1.8 MB, is one
// huge page, not 450 faults); smaller ones come from the heap.
constexpr size_t kMappedFrom = kHugePage / 2;
// Planes kept for reuse: a sequence holds two frames at a time (one rendering, one being
// written), each of up to 1 + kPassCount planes and 16 Cryptomatte ranks per layer; and
// the EXR encoders' three rooms a thread (exr_file.cpp), for up to 16 threads.
constexpr size_t kMaxKept = 2 * (1 + kPassCount + kCryptomatteKinds * CryptomattePlanes::kMaxRanks) + 3 * 16;

size_t mappedLength(size_t bytes) { return (bytes + kHugePage - 1) / kHugePage * kHugePage; }

/// `length` bytes on a 2 MiB boundary, or null when the address space has no room.
void* mapAligned(size_t length) {
  void* raw = mmap(nullptr, length + kHugePage, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (raw == MAP_FAILED) return nullptr;
  const auto begin = reinterpret_cast<std::uintptr_t>(raw);
  const std::uintptr_t aligned = (begin + kHugePage - 1) & ~(kHugePage - 1);
  if (aligned > begin) munmap(raw, aligned - begin);
  const std::uintptr_t end = begin + length + kHugePage;
  if (end > aligned + length) munmap(reinterpret_cast<void*>(aligned + length), end - (aligned + length));
  // Advice only: where the kernel has no huge pages (or THP is off) the plane is paged as usual.
  madvise(reinterpret_cast<void*>(aligned), length, MADV_HUGEPAGE);
  return reinterpret_cast<void*>(aligned);
}

struct KeptPlanes {
  std::mutex mutex;
  std::pair<void*, size_t> planes[kMaxKept];
  size_t count = 0;

  void* take(size_t length) {
    std::lock_guard lock(mutex);
    for (size_t k = 0; k < count; ++k)
      if (planes[k].second == length) {
        void* p = planes[k].first;
        planes[k] = planes[--count];
        return p;
      }
    return nullptr;
  }
  bool keep(void* p, size_t length) {
    std::lock_guard lock(mutex);
    if (count == kMaxKept) return false;
    planes[count++] = {p, length};
    return true;
  }
  void releaseAll() {
    std::lock_guard lock(mutex);
    for (size_t k = 0; k < count; ++k) munmap(planes[k].first, planes[k].second);
    count = 0;
  }
};

// Never destroyed: a plane may be freed by a static object's destructor at exit.
KeptPlanes& kept() {
  static KeptPlanes* planes = new KeptPlanes;
  return *planes;
}

}  // namespace

void* allocatePixels(size_t bytes) {
  if (bytes < kMappedFrom) return ::operator new(bytes);
  const size_t length = mappedLength(bytes);
  if (void* p = kept().take(length)) return p;
  void* p = mapAligned(length);
  if (!p) {
    // Planes of another size may be what fills the address space.
    kept().releaseAll();
    p = mapAligned(length);
  }
  if (!p) throw std::bad_alloc();
  return p;
}

void freePixels(void* pixels, size_t bytes) noexcept {
  if (!pixels) return;
  if (bytes < kMappedFrom) {
    ::operator delete(pixels);
    return;
  }
  const size_t length = mappedLength(bytes);
  if (!kept().keep(pixels, length)) munmap(pixels, length);
}

}  // namespace spindle
