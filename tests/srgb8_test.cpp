// srgb8: the PNG writer's table-driven 8-bit sRGB curve.
#include <bit>
#include <cmath>
#include <cstdint>

#include <gtest/gtest.h>

#include "image/srgb8.h"

using namespace spindle;

// The PNG writer's table-driven 8-bit sRGB equals the reference formula: at every bucket
// edge and code threshold (where a table could be off by one), on a sweep of every 61st
// float in [0, 1], and on what lies outside [0, 1].
TEST(Srgb8, EqualsTheReference) {
  size_t checked = 0, wrong = 0;
  auto probe = [&](std::uint32_t bits) {
    const float v = std::bit_cast<float>(bits);
    wrong += srgb8(v) != srgb8Reference(v);
    ++checked;
  };
  for (std::uint32_t b = 0; b <= 0x3f80u; ++b)
    for (std::uint32_t d = 0; d < 3; ++d) probe((b << 16) + d), probe((b << 16) - 1 - d);
  for (std::uint32_t bits = 0; bits <= 0x3f800000u; bits += 61) probe(bits);
  for (int k = 1; k < 256; ++k) {  // around each code's first float, found by bisection here
    std::uint32_t lo = 0, hi = 0x3f800000u;
    while (lo < hi) {
      const std::uint32_t mid = lo + (hi - lo) / 2;
      if (srgb8Reference(std::bit_cast<float>(mid)) >= k) hi = mid;
      else lo = mid + 1;
    }
    for (std::uint32_t d = 0; d < 4; ++d) probe(lo + d), probe(lo - 1 - d);
  }
  EXPECT_EQ(wrong, 0u) << "of " << checked;
  EXPECT_GT(checked, 17000000u);
  for (float v : {-1.0f, -0.0f, 0.0f, 1.0f, 1.5f, 1e30f, INFINITY, -INFINITY, NAN}) EXPECT_EQ(srgb8(v), srgb8Reference(v)) << v;
  EXPECT_EQ(srgb8(0.5f), 188);  // 1.055 · 0.5^(1/2.4) − 0.055 = 0.7354
}
