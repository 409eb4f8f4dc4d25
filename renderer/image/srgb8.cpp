// srgb8 (srgb8.h). Floats in (0, 1) are bucketed by their top 16 bits (sign, exponent,
// 7 mantissa bits). Each bucket starts at the code of its smallest float, and no bucket
// spans more than one step of the curve (checked when the tables are built: the
// steepest bucket, just below 1, spans 0.87 of a code), so one compare against the
// smallest float of the next code finishes the job. Both tables come from the reference
// itself, so the result is the reference's wherever the reference never decreases with
// its input (tests/image_io_test.cpp sweeps that).
#include "image/srgb8.h"

#include <bit>
#include <cmath>

#include "spindle/image/image_io.h"

namespace spindle {

namespace {

constexpr std::uint32_t kOneBits = 0x3f800000u;  // 1.0f
constexpr std::uint32_t kBuckets = kOneBits >> 16;

struct Tables {
  std::uint8_t base[kBuckets];
  float threshold[257];  // threshold[k]: smallest float whose code is >= k; [256] = +inf
  bool exact = true;     // false: a bucket spans two steps; srgb8 falls back to the reference
  Tables() {
    for (std::uint32_t b = 0; b < kBuckets; ++b) {
      base[b] = srgb8Reference(std::bit_cast<float>(b << 16));
      const std::uint8_t last = srgb8Reference(std::bit_cast<float>(((b + 1) << 16) - 1));
      exact &= last <= base[b] + 1;
    }
    threshold[0] = 0;
    for (int k = 1; k <= 255; ++k) {  // bisection on the bit patterns of [0, 1]
      std::uint32_t lo = 0, hi = kOneBits;
      while (lo < hi) {
        const std::uint32_t mid = lo + (hi - lo) / 2;
        if (srgb8Reference(std::bit_cast<float>(mid)) >= k) hi = mid;
        else lo = mid + 1;
      }
      threshold[k] = std::bit_cast<float>(lo);
    }
    threshold[256] = INFINITY;
  }
};

const Tables& tables() {
  static const Tables t;
  return t;
}

}  // namespace

std::uint8_t srgb8Reference(float linear) { return static_cast<std::uint8_t>(std::floor(linearToSrgb(linear) * 255.0f + 0.5f)); }

std::uint8_t srgb8(float v) {
  if (!(v > 0)) return 0;  // and NaN
  if (v >= 1) return 255;
  const Tables& t = tables();
  if (!t.exact) return srgb8Reference(v);
  const std::uint8_t code = t.base[std::bit_cast<std::uint32_t>(v) >> 16];
  return static_cast<std::uint8_t>(code + (v >= t.threshold[code + 1]));
}

}  // namespace spindle
