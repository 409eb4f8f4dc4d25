#pragma once
// Movies through the ffmpeg executable (Debian's `ffmpeg` package), run without a shell.
#include <string>

namespace spindle {

/// ffmpeg's path on PATH, or "" when it is not installed.
std::string findFfmpeg();

/// Encodes `framesDir`/000001.png... at `fps` into `output` (H.264 in MP4, yuv420p, sizes
/// padded to even), written under a temporary name and renamed. Throws ModuleError when
/// ffmpeg is missing, RenderError with ffmpeg's own words when it fails.
void encodeMovie(const std::string& framesDir, double fps, const std::string& output);

}  // namespace spindle
