// Pixel planes (spindle/image/pixel_plane.h): large planes on 2 MiB boundaries, freed
// planes reused by the next frame's, and a plane the address space cannot hold is
// std::bad_alloc (which newFramebuffer turns into the retryable ResourceError).
#include "spindle/image/pixel_plane.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <new>

namespace spindle {
namespace {

constexpr size_t kHugePage = size_t{2} << 20;

std::uintptr_t address(const PixelPlane& p) { return reinterpret_cast<std::uintptr_t>(p.data()); }

TEST(PixelPlane, LargePlanesStartOnAHugePageBoundaryAndHoldTheirValues) {
  const size_t n = 4 * 640 * 360;  // a 640x360 RGBA frame: 3.7 MB
  PixelPlane p(n, 0.0f);
  EXPECT_EQ(address(p) % kHugePage, 0u);
  for (size_t k = 0; k < n; ++k) p[k] = static_cast<float>(k % 1000);
  const PixelPlane copy = p;
  EXPECT_EQ(address(copy) % kHugePage, 0u);
  EXPECT_NE(copy.data(), p.data());
  for (size_t k = 0; k < n; k += 997) ASSERT_EQ(copy[k], static_cast<float>(k % 1000));
}

TEST(PixelPlane, SmallPlanesComeFromTheHeap) {
  PixelPlane p(64 * 48 * 4, 1.5f);
  EXPECT_EQ(address(p) % alignof(float), 0u);
  EXPECT_EQ(p.back(), 1.5f);
}

TEST(PixelPlane, AFreedPlaneIsTheNextOneOfItsSize) {
  // The next frame takes the pages the last one touched, values and all (a fresh mapping
  // would read zeros): no page faults per frame.
  PixelAllocator<float> allocator;
  const size_t n = 3 * 1920 * 1080;
  float* first = allocator.allocate(n);
  first[0] = 7.0f, first[n - 1] = 9.0f;
  allocator.deallocate(first, n);
  float* again = allocator.allocate(n);
  EXPECT_EQ(again, first);
  EXPECT_EQ(again[0], 7.0f);
  EXPECT_EQ(again[n - 1], 9.0f);
  float* other = allocator.allocate(n);  // while `again` is held: storage of its own
  EXPECT_NE(other, again);
  other[n - 1] = 1.0f;
  EXPECT_EQ(again[n - 1], 9.0f);
  allocator.deallocate(other, n);
  allocator.deallocate(again, n);
}

TEST(PixelPlane, APlaneTheAddressSpaceCannotHoldIsBadAlloc) {
  EXPECT_THROW(PixelPlane(size_t{1} << 46), std::bad_alloc);  // 256 TiB
  PixelPlane after(4 * 640 * 360, 0.0f);  // and the allocator still works
  EXPECT_EQ(after.size(), 4u * 640 * 360);
}

}  // namespace
}  // namespace spindle
