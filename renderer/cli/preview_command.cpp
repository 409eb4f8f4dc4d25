// `spindle preview PATTERN -o OUT`: a contact sheet, GIF or movie of frames on disk; and
// the same after `spindle render --preview OUT`.
#include <cstdio>

#include "cli/commands.h"
#include "spindle/preview/preview.h"
#include "spindle/scene/frame_spec.h"

namespace spindle::cli {

std::string previewLine(const PreviewSummary& s, const std::string& output) {
  char buf[512];
  const char* frames = s.frames == 1 ? "frame" : "frames";
  if (s.kind == "contact sheet")
    std::snprintf(buf, sizeof buf, "preview: contact sheet, %d %s in %d x %d, %dx%d -> ", s.frames, frames, s.columns, s.rows, s.width, s.height);
  else if (s.kind == "GIF")
    std::snprintf(buf, sizeof buf, "preview: GIF, %d %s of %dx%d, %d/100 s each (%.4g fps) -> ", s.frames, frames, s.width, s.height,
                  s.gifDelay, 100.0 / s.gifDelay);
  else
    std::snprintf(buf, sizeof buf, "preview: %s, %d %s of %dx%d -> ", s.kind.c_str(), s.frames, frames, s.width, s.height);
  return buf + output;
}

int runPreview(const PreviewArgs& a) {
  PreviewOptions o;
  o.pattern = a.pattern;
  if (a.frames) o.frames = parseFrameSpec(*a.frames);
  o.output = a.output;
  o.fps = a.fps;
  o.columns = a.columns;
  o.width = a.width;
  std::fprintf(stderr, "%s\n", previewLine(writePreview(o), o.output).c_str());
  return 0;
}

}  // namespace spindle::cli
