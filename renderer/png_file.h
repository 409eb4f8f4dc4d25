#pragma once
// PNG frames through libpng, without OpenImageIO: sRGB-encoded 8- or 16-bit RGB(A), the
// sRGB, gAMA and cHRM chunks, a fixed tIME, and the frame's attributes as tEXt chunks.
#include <string>

#include "spindle/framebuffer.h"
#include "spindle/image_io.h"
#include "spindle/scene.h"

namespace spindle {

/// Writes `fb` to `path`. Throws RenderError (libpng's or the system's words; no path:
/// writeAtomically names the final one).
void writePng(const std::string& path, const Framebuffer& fb, const RenderSettings& settings, const FrameMetadata& meta);

}  // namespace spindle
