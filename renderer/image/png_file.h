#pragma once
// PNG frames through libpng, without OpenImageIO: sRGB-encoded 8- or 16-bit RGB(A), the
// sRGB, gAMA and cHRM chunks, a fixed tIME, and the frame's attributes as tEXt chunks.
#include <string>

#include "spindle/image/framebuffer.h"
#include "spindle/image/image_io.h"
#include "spindle/image/row_progress.h"
#include "spindle/scene/scene.h"

namespace spindle {

/// Writes `fb` to `path`, each row once `rows` (if given) says it is final. Throws
/// RenderError (libpng's or the system's words; no path: writeAtomically names the final
/// one), FrameAbandoned when the frame will not be finished.
void writePng(const std::string& path, const Framebuffer& fb, const RenderSettings& settings, const FrameMetadata& meta,
              RowProgress* rows = nullptr);

/// inspectFrameFile for PNG: the signature, then chunk after chunk by their lengths (each
/// inside the file, the critical ones' CRCs checked except IDAT's, which would mean
/// reading every pixel) to IEND; IHDR gives the size, tEXt chunks the attributes.
FrameFileHeader inspectPng(const std::string& path);

}  // namespace spindle
