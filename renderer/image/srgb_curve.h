#pragma once
// The sRGB transfer curve (IEC 61966-2-1), both ways, header-only so that the PNG writer
// and the image module (reports, previews) map colour with the same code.
#include <cmath>

namespace spindle::srgb {

/// Linear [0, 1] to an sRGB-encoded value in [0, 1]; clamps, and maps NaN to 0.
inline float encode(float v) {
  if (!(v > 0)) return 0;
  if (v >= 1) return 1;
  return v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1 / 2.4f) - 0.055f;
}

/// An sRGB-encoded value (a PNG's code value / 255) back to linear light.
inline float decode(float e) {
  return e <= 0.04045f ? e / 12.92f : std::pow((e + 0.055f) / 1.055f, 2.4f);
}

}  // namespace spindle::srgb
