#pragma once
/// Previews of a rendered sequence, to look at it without opening every frame: a
/// contact sheet (.png), an animated GIF (.gif) or a movie (.mp4, through the ffmpeg
/// executable). EXR and PNG frames alike, tone-mapped the way the PNG writer maps colour
/// and shown over black. Loads OpenImageIO (the image module) on demand.
#include <optional>
#include <string>
#include <vector>

namespace spindle {

struct PreviewOptions {
  std::string pattern;                    ///< the frames' path with a run of '#'
  std::optional<std::vector<int>> frames; ///< none: every frame on disk that the pattern names
  std::string output;                     ///< .png (contact sheet), .gif, .mp4
  double fps = 24;                        ///< GIF and movie; a GIF plays at most 100 (one hundredth a frame)
  int columns = 0;                        ///< contact sheet: 0 = up to 8
  int width = 0;                          ///< thumbnail width for sheets (0 = up to 200); frame width for GIF/MP4 (0 = as rendered)
};

struct PreviewSummary {
  std::string kind;           ///< "contact sheet", "GIF", "MP4"
  int frames = 0;
  int width = 0, height = 0;  ///< of the sheet, or of each frame
  int columns = 0, rows = 0;  ///< contact sheet
  int gifDelay = 0;           ///< GIF: hundredths of a second per frame, round(100 / fps)
};

/// The GIF delay for `fps`: GIF counts in hundredths of a second, so 24 fps is stored as 4
/// and plays at 25.
int gifDelayFor(double fps);

/// Checks what can be checked before anything renders (the output's type and folder,
/// made when `create`; the fps; the ffmpeg executable for .mp4; the labels' font):
/// UsageError, or ModuleError when a piece is missing.
void checkPreview(const PreviewOptions& options, bool create);

/// Writes the preview; throws UsageError (bad options), InputError (a frame missing or
/// unreadable), ModuleError (no image module, no ffmpeg) or RenderError (cannot write).
PreviewSummary writePreview(const PreviewOptions& options);

}  // namespace spindle
