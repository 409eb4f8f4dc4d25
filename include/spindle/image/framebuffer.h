#pragma once
/// The pixels of one rendered frame, linear light, rows top to bottom.
#include "spindle/image/pixel_plane.h"

namespace spindle {

struct Framebuffer {
  int width = 0, height = 0;
  PixelPlane rgba;    ///< 4 per pixel: RGB as the camera saw it (sky included), A = coverage by geometry
  PixelPlane depth;   ///< 1 per pixel, camera-space distance of the nearest hit (+inf: none); empty unless asked
  PixelPlane normal;  ///< 3 per pixel, mean world-space shading normal of the hits; empty unless asked
  PixelPlane albedo;  ///< 3 per pixel, mean surface albedo (0 for sky); empty unless asked
  PixelPlane id;      ///< 1 per pixel: object index + 1 of the nearest hit, 0 for ground and sky; empty unless asked
  /// 2 per pixel (u, v): the screen-space motion, in pixels (+u right, +v up), of the
  /// nearest hit's surface point from this frame's time to the next frame's; 0 for the
  /// sky; empty unless asked.
  PixelPlane motion;
  /// 1 per pixel: the samples it took (render.noise_threshold stops pixels early); empty unless asked.
  PixelPlane samples;

  size_t pixelCount() const { return static_cast<size_t>(width) * static_cast<size_t>(height); }
};

}  // namespace spindle
