// half_float: the EXR writer's float-to-half conversion.
#include <bit>
#include <cmath>
#include <cstdint>
#include <vector>

#include <gtest/gtest.h>
#include <Imath/half.h>

#include "image/half_float.h"

using namespace spindle;

// The EXR writer's half conversion (F16C where the CPU has it) gives Imath's bits: around
// every rounding boundary between two halves, on a sweep of every 251st float, and for
// NaNs, whose payloads F16C would keep differently (the writer hands those to Imath).
TEST(HalfFloat, ImathBitsOnEveryCpu) {
  // A positive half's value (0x7c00, infinity, as 65536: the overflow boundary is 65520).
  auto value = [](std::uint32_t h) {
    const int e = static_cast<int>(h >> 10), m = static_cast<int>(h & 1023);
    return e == 0 ? std::ldexp(static_cast<float>(m), -24) : std::ldexp(static_cast<float>(1024 + m), e - 25);
  };
  std::vector<float> in;
  for (std::uint32_t h = 0; h < 0x7c00u; ++h)  // positive finite halves and the midpoints after them; signs below
    for (float m : {value(h), 0.5f * (value(h) + value(h + 1))})
      for (int d = -2; d <= 2; ++d) in.push_back(std::bit_cast<float>(std::bit_cast<std::uint32_t>(m) + static_cast<std::uint32_t>(d)));
  for (std::uint64_t bits = 0; bits < (1ull << 32); bits += 251) in.push_back(std::bit_cast<float>(static_cast<std::uint32_t>(bits)));
  const size_t n = in.size();
  for (size_t i = 0; i < n; i += 3) in.push_back(-in[i]);
  for (std::uint32_t payload : {0x7fc00000u, 0x7f800001u, 0x7fa5a5a5u, 0xffc00001u, 0x7fffffffu}) {
    in.push_back(1.0f);
    in.push_back(std::bit_cast<float>(payload));  // a NaN among ordinary values
  }
  std::vector<std::uint16_t> out(in.size());
  floatsToHalves(in.data(), in.size(), out.data());
  size_t wrong = 0;
  for (size_t i = 0; i < in.size(); ++i) wrong += out[i] != imath_float_to_half(in[i]);
  EXPECT_EQ(wrong, 0u) << "of " << in.size() << (halvesUseF16c() ? " (F16C)" : " (no F16C on this CPU: Imath only)");
}
