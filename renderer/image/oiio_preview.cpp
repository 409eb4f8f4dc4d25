// Previews in the image module (preview_job.h): contact sheets and GIFs through
// OpenImageIO, frames for ffmpeg. Every frame goes through displayImage, RGB over black.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>

#include "image/oiio_display.h"
#include "image/preview_job.h"
#include "spindle/error.h"
#include "spindle/support/atomic_file.h"

namespace spindle {

namespace {

/// Frame `i` of the job as 8-bit sRGB RGB, `width` wide (0: as it is), float pixels.
OIIO::ImageBuf frameImage(const PreviewJob& job, size_t i, int width, int height) {
  OIIO::ImageBuf in(job.files[i]);
  if (!in.read(0, 0, true, OIIO::TypeDesc::FLOAT)) throw InputError("cannot read '" + job.files[i] + "': " + in.geterror());
  OIIO::ImageBuf f;
  f.copy(displayImage(in, false), OIIO::TypeDesc::FLOAT);
  if (width > 0 && (width != f.spec().width || height != f.spec().height))
    f = OIIO::ImageBufAlgo::resize(f, "", 0, OIIO::ROI(0, width, 0, height, 0, 1, 0, 3));
  return f;
}

void check(bool ok, const std::string& what, const std::string& error) {
  if (!ok) throw RenderError(what + ": " + error);
}

PreviewMade contactSheet(const PreviewJob& job) {
  OIIO::ImageBuf probe(job.files[0]);
  if (!probe.init_spec(job.files[0], 0, 0)) throw InputError("cannot read '" + job.files[0] + "': " + probe.geterror());
  const OIIO::ImageSpec& first = probe.spec();
  const int n = static_cast<int>(job.files.size());
  PreviewMade made;
  made.columns = job.columns > 0 ? std::min(job.columns, n) : std::min(n, 8);
  made.rows = (n + made.columns - 1) / made.columns;
  const int tw = job.width > 0 ? job.width : std::min(first.width, 200);
  const int th = std::max(1, static_cast<int>(std::lround(static_cast<double>(tw) * first.height / first.width)));
  const int gap = 8, label = 20;
  made.width = gap + made.columns * (tw + gap);
  made.height = gap + made.rows * (th + label + gap);
  OIIO::ImageBuf sheet(OIIO::ImageSpec(made.width, made.height, 3, OIIO::TypeDesc::FLOAT));
  const float background[3] = {0.125f, 0.125f, 0.13f}, text[3] = {0.85f, 0.85f, 0.85f};
  OIIO::ImageBufAlgo::fill(sheet, background);
  for (int i = 0; i < n; ++i) {
    const int x = gap + (i % made.columns) * (tw + gap), y = gap + (i / made.columns) * (th + label + gap);
    const OIIO::ImageBuf thumb = frameImage(job, static_cast<size_t>(i), tw, th);
    check(OIIO::ImageBufAlgo::paste(sheet, x, y, 0, 0, thumb), "contact sheet", sheet.geterror());
    check(OIIO::ImageBufAlgo::render_text(sheet, x + tw / 2, y + th + 15, std::to_string(job.frames[static_cast<size_t>(i)]), 13,
                                          job.font, text, OIIO::ImageBufAlgo::TextAlignX::Center),
          "contact sheet label (font '" + job.font + "')", sheet.geterror());
  }
  writeAtomically(job.output, [&](const std::string& tmp) {
    if (!sheet.write(tmp, OIIO::TypeDesc::UINT8, "png")) throw RenderError(sheet.geterror());
  });
  return made;
}

void checkSize(const PreviewJob& job, size_t i, const OIIO::ImageSpec& spec, const PreviewMade& made) {
  if (spec.width != made.width || spec.height != made.height)
    throw InputError("'" + job.files[i] + "' is " + std::to_string(spec.width) + "x" + std::to_string(spec.height) + ", the first frame " +
                     std::to_string(made.width) + "x" + std::to_string(made.height) + ": a preview's frames share one size");
}

/// Frame `i` at the size of the movie or GIF: the first frame sets it (`job.width` wide,
/// or as rendered); every later one must match, a GIF's frames share one size.
OIIO::ImageBuf movieFrame(const PreviewJob& job, size_t i, PreviewMade& made) {
  if (i == 0) {
    OIIO::ImageBuf probe(job.files[0]);
    if (!probe.init_spec(job.files[0], 0, 0)) throw InputError("cannot read '" + job.files[0] + "': " + probe.geterror());
    made.width = probe.spec().width, made.height = probe.spec().height;
    if (job.width > 0 && job.width != made.width) {
      made.height = std::max(1, static_cast<int>(std::lround(static_cast<double>(job.width) * made.height / made.width)));
      made.width = job.width;
    }
  }
  OIIO::ImageBuf f = frameImage(job, i, job.width > 0 ? made.width : 0, made.height);  // as rendered unless --width
  checkSize(job, i, f.spec(), made);
  return f;
}

/// Frames are read, mapped and appended one at a time: memory holds one frame, not the sequence.
PreviewMade gif(const PreviewJob& job) {
  PreviewMade made;
  // Sizes from the headers first, so that a mismatch is a bad input (exit 3), found before
  // anything is written.
  for (size_t i = 0; i < job.files.size() && job.width <= 0; ++i) {
    OIIO::ImageBuf probe(job.files[i]);
    if (!probe.init_spec(job.files[i], 0, 0)) throw InputError("cannot read '" + job.files[i] + "': " + probe.geterror());
    if (i == 0) made.width = probe.spec().width, made.height = probe.spec().height;
    else checkSize(job, i, probe.spec(), made);
  }
  writeAtomically(job.output, [&](const std::string& tmp) {
    auto out = OIIO::ImageOutput::create("gif");
    if (!out) throw RenderError("OpenImageIO has no GIF writer: " + OIIO::geterror());
    std::vector<std::uint8_t> px;
    for (size_t i = 0; i < job.files.size(); ++i) {
      const OIIO::ImageBuf frame = movieFrame(job, i, made);
      OIIO::ImageSpec spec(made.width, made.height, 3, OIIO::TypeDesc::UINT8);
      // OpenImageIO stores the delay as (int)(100 / FramesPerSecond): ask for the rate
      // whose truncation is the delay wanted.
      spec.attribute("FramesPerSecond", static_cast<float>(100.0 / (job.gifDelay + 0.25)));
      if (i == 0) {
        const std::vector<OIIO::ImageSpec> specs(job.files.size(), spec);
        if (!out->open(tmp, static_cast<int>(specs.size()), specs.data())) throw RenderError(out->geterror());
      } else if (!out->open(tmp, spec, OIIO::ImageOutput::AppendSubimage)) {
        throw RenderError(out->geterror());
      }
      px.resize(static_cast<size_t>(made.width) * static_cast<size_t>(made.height) * 3);
      frame.get_pixels(OIIO::ROI::All(), OIIO::TypeDesc::UINT8, px.data());
      if (!out->write_image(OIIO::TypeDesc::UINT8, px.data())) throw RenderError(out->geterror());
    }
    if (!out->close()) throw RenderError(out->geterror());
  });
  return made;
}

PreviewMade pngFrames(const PreviewJob& job) {
  PreviewMade made;
  for (size_t i = 0; i < job.files.size(); ++i) {
    const OIIO::ImageBuf f = movieFrame(job, i, made);
    char name[32];
    std::snprintf(name, sizeof name, "%06zu.png", i + 1);
    const std::string path = (std::filesystem::path(job.output) / name).string();
    if (!f.write(path, OIIO::TypeDesc::UINT8, "png")) throw RenderError(f.geterror());
  }
  return made;
}

}  // namespace

PreviewMade makePreview(const PreviewJob& job) {
  if (job.files.empty()) throw InputError("no frames to preview");
  switch (job.kind) {
    case PreviewJob::ContactSheet: return contactSheet(job);
    case PreviewJob::Gif: return gif(job);
    case PreviewJob::PngFrames: return pngFrames(job);
  }
  return {};
}

}  // namespace spindle
