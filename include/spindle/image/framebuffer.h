#pragma once
/// The pixels of one rendered frame, linear light, rows top to bottom.
#include <array>

#include "spindle/image/pixel_plane.h"
#include "spindle/scene/passes.h"

namespace spindle {

struct Framebuffer {
  int width = 0, height = 0;
  PixelPlane rgba;  ///< 4 per pixel: RGB as the camera saw it (sky included), A = coverage by geometry
  /// One plane per pass (passes.h: its components per pixel, interleaved); empty unless
  /// the scene asks for that pass.
  std::array<PixelPlane, kPassCount> passes;

  // (Always inlined: the kernels call them; see PassSet.)
  [[gnu::always_inline]] PixelPlane& pass(Pass p) { return passes[static_cast<size_t>(p)]; }
  [[gnu::always_inline]] const PixelPlane& pass(Pass p) const { return passes[static_cast<size_t>(p)]; }
  size_t pixelCount() const { return static_cast<size_t>(width) * static_cast<size_t>(height); }
};

}  // namespace spindle
