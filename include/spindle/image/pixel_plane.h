#pragma once
/// Storage for a frame's pixel planes. A plane of a 640x360 RGBA frame is 3.7 MB: taken
/// from the heap, its first touch costs some 900 page faults, 11 ms on the farm's virtual
/// machines, which a one-frame task pays in full. Planes of 1 MiB and more are therefore
/// mapped on 2 MiB boundaries with MADV_HUGEPAGE (two faults where the kernel has huge
/// pages to give), and a freed plane is kept for the next frame's, as the heap would.
#include <cstddef>
#include <new>
#include <vector>

namespace spindle {

/// `bytes` of storage aligned for any scalar; throws std::bad_alloc.
void* allocatePixels(size_t bytes);
/// Gives back what allocatePixels(bytes) returned.
void freePixels(void* pixels, size_t bytes) noexcept;

template <class T>
struct PixelAllocator {
  using value_type = T;
  PixelAllocator() = default;
  template <class U>
  PixelAllocator(const PixelAllocator<U>&) noexcept {}
  T* allocate(size_t n) {
    if (n > static_cast<size_t>(-1) / sizeof(T)) throw std::bad_array_new_length();
    return static_cast<T*>(allocatePixels(n * sizeof(T)));
  }
  void deallocate(T* p, size_t n) noexcept { freePixels(p, n * sizeof(T)); }
  template <class U>
  bool operator==(const PixelAllocator<U>&) const noexcept {
    return true;
  }
};

using PixelPlane = std::vector<float, PixelAllocator<float>>;

}  // namespace spindle
