#pragma once
// Images as people look at them (the image module only: it links OpenImageIO): 8-bit sRGB
// by the PNG writer's own curve and rounding, for diff reports and previews.
#include <OpenImageIO/imagebuf.h>

namespace spindle {

/// Whether `buf` holds sRGB-encoded values (a PNG, a GIF...) rather than linear light.
bool holdsSrgb(const OIIO::ImageBuf& buf);

/// `src` as an 8-bit sRGB image: R, G, B (or its first channel as grey), linear light
/// encoded by the sRGB curve unless it already is. keepAlpha: RGBA with straight alpha,
/// as Spindle's PNGs (colour divided by partial alpha); else RGB over black.
OIIO::ImageBuf displayImage(const OIIO::ImageBuf& src, bool keepAlpha);

}  // namespace spindle
