#pragma once
// What `spindle preview` (renderer/preview/preview.cpp) asks of the image module
// (oiio_preview.cpp): frames read, tone-mapped the way the PNG writer maps colour, and
// laid out as a contact sheet, an animated GIF, or a folder of PNG frames for ffmpeg.
#include <string>
#include <vector>

namespace spindle {

struct PreviewJob {
  enum Kind { ContactSheet, Gif, PngFrames } kind = ContactSheet;
  std::vector<std::string> files;  ///< the frames' images, in order
  std::vector<int> frames;         ///< their frame numbers (the sheet's labels)
  std::string output;              ///< the sheet or GIF; for PngFrames a folder (000001.png, ...)
  int gifDelay = 4;                ///< GIF: hundredths of a second per frame
  int columns = 0;                 ///< sheet: 0 = up to 8
  int width = 0;                   ///< sheet: thumbnail width (0 = up to 200); else the frames' (0 = as rendered)
  std::string font;                ///< sheet: a TrueType font file for the labels
};

struct PreviewMade {
  int width = 0, height = 0;  ///< of the sheet, or of each frame
  int columns = 0, rows = 0;  ///< sheet only
};

}  // namespace spindle
