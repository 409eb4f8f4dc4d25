#pragma once
// 8-bit sRGB code values, fast and exact: the same code as
// floor(linearToSrgb(v) * 255 + 0.5) for every float, at a table lookup and a compare
// instead of a powf (a 640x360 PNG converts 690,000 values).
#include <cstdint>

namespace spindle {

/// The reference: linearToSrgb (image_io.h), scaled and rounded as PNG frames store it.
std::uint8_t srgb8Reference(float linear);

/// The same value through tables built on first use.
std::uint8_t srgb8(float linear);

}  // namespace spindle
