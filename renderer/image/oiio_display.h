#pragma once
// Images as people look at them (the image module only: it links OpenImageIO): 8-bit sRGB
// by the PNG writer's own curve and rounding, for diff reports and previews.
#include <memory>

#include <OpenImageIO/imagebuf.h>

#include "image/display_transform.h"

namespace spindle {

/// Whether `buf` holds sRGB-encoded values (a PNG, a GIF...) rather than linear light.
bool holdsSrgb(const OIIO::ImageBuf& buf);

/// `src` as an 8-bit sRGB image: R, G, B (or its first channel as grey), linear light
/// encoded by the sRGB curve unless it already is. keepAlpha: RGBA with straight alpha,
/// as Spindle's PNGs (colour divided by partial alpha); else RGB over black.
OIIO::ImageBuf displayImage(const OIIO::ImageBuf& src, bool keepAlpha);

/// render.color's display transform through OpenImageIO's ColorConfig (OpenColorIO): the
/// working space to the display and view (the config's defaults where not named), with
/// the look; null with `problem` set when the config or a name is wrong.
std::shared_ptr<const DisplayTransform> makeOcioDisplay(const ColorSettings& color, ColorProblem& problem);

}  // namespace spindle
