#pragma once
// EXR frames through OpenEXR's Core API (openexr.h), without OpenImageIO: scanline files
// with R G B A and the passes, every compression OpenEXR has, and ZIP/ZIPS chunks
// deflated by libdeflate (deflate.h) instead of zlib.
#include <string>

#include "spindle/image/framebuffer.h"
#include "spindle/image/image_io.h"
#include "spindle/image/row_progress.h"
#include "spindle/scene/scene.h"

namespace spindle {

/// Writes `fb` to `path`, deflating ZIP/ZIPS chunks on up to `threads` threads (the file
/// is the same for any number). With `rows`, chunks are encoded on this thread as their
/// rows become final, and the rest on `threads` once all are. Throws RenderError (what
/// failed, OpenEXR's or the system's words; no path: writeAtomically names the final
/// one), FrameAbandoned when the frame will not be finished.
void writeExr(const std::string& path, const Framebuffer& fb, const RenderSettings& settings, const FrameMetadata& meta,
              int threads = 1, RowProgress* rows = nullptr);

/// inspectFrameFile for EXR: the header through OpenEXR (chunk reconstruction off, so a
/// damaged table is told rather than repaired), then every chunk's leader read and its
/// data checked to lie inside the file. No pixel is decoded.
FrameFileHeader inspectExr(const std::string& path);

}  // namespace spindle
