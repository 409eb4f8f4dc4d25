#pragma once
/// The pixels of one rendered frame, linear light, rows top to bottom.
#include <array>

#include "spindle/image/cryptomatte_planes.h"
#include "spindle/image/pixel_plane.h"
#include "spindle/scene/cryptomatte.h"
#include "spindle/scene/passes.h"

namespace spindle {

struct Framebuffer {
  int width = 0, height = 0;
  PixelPlane rgba;  ///< 4 per pixel: RGB as the camera saw it (sky included), A = coverage by geometry
  /// One plane per pass (passes.h: its components per pixel, interleaved); empty unless
  /// the scene asks for that pass.
  std::array<PixelPlane, kPassCount> passes;
  /// Cryptomatte (render.cryptomatte), per layer (CryptomatteKind): each pixel's (id,
  /// coverage) pairs in decreasing coverage, rank by rank (cryptomatte_planes.h); empty
  /// for a layer the scene does not ask for.
  std::array<CryptomattePlanes, kCryptomatteKinds> cryptomatte;

  // (Always inlined: the kernels call them; see PassSet.)
  [[gnu::always_inline]] PixelPlane& pass(Pass p) { return passes[static_cast<size_t>(p)]; }
  [[gnu::always_inline]] const PixelPlane& pass(Pass p) const { return passes[static_cast<size_t>(p)]; }
  [[gnu::always_inline]] CryptomattePlanes& crypto(CryptomatteKind k) { return cryptomatte[static_cast<size_t>(k)]; }
  [[gnu::always_inline]] const CryptomattePlanes& crypto(CryptomatteKind k) const { return cryptomatte[static_cast<size_t>(k)]; }
  size_t pixelCount() const { return static_cast<size_t>(width) * static_cast<size_t>(height); }
};

}  // namespace spindle
