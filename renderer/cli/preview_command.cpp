// `spindle preview PATTERN -o OUT`: a contact sheet, GIF or movie of frames on disk; and
// the same after `spindle render --preview OUT`.
#include <cstdio>

#include "cli/commands.h"
#include "spindle/preview/preview.h"
#include "spindle/scene/frame_spec.h"

namespace spindle::cli {

void printPreview(const PreviewSummary& s, const std::string& output) {
  if (s.kind == "contact sheet")
    std::fprintf(stderr, "preview: %s, %d frames in %d x %d, %dx%d -> %s\n", s.kind.c_str(), s.frames, s.columns, s.rows, s.width,
                 s.height, output.c_str());
  else if (s.kind == "GIF")
    std::fprintf(stderr, "preview: GIF, %d frames of %dx%d, %d/100 s each (%.4g fps) -> %s\n", s.frames, s.width, s.height, s.gifDelay,
                 100.0 / s.gifDelay, output.c_str());
  else
    std::fprintf(stderr, "preview: %s, %d frames of %dx%d -> %s\n", s.kind.c_str(), s.frames, s.width, s.height, output.c_str());
}

int runPreview(const PreviewArgs& a) {
  PreviewOptions o;
  o.pattern = a.pattern;
  if (a.frames) o.frames = parseFrameSpec(*a.frames);
  o.output = a.output;
  o.fps = a.fps;
  o.columns = a.columns;
  o.width = a.width;
  printPreview(writePreview(o), o.output);
  return 0;
}

}  // namespace spindle::cli
