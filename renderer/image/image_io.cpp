// Frames to files (exr_file.cpp, png_file.cpp: OpenEXR and libpng, no OpenImageIO) and
// arbitrary images back (OpenImageIO, through the image module loaded on demand).
#include "spindle/image/image_io.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <new>

#include "image/display_transform.h"
#include "image/exr_dwa_module.h"
#include "image/exr_file.h"
#include "image/frame_attributes.h"
#include "image/image_module.h"
#include "image/png_file.h"
#include "image/srgb_curve.h"
#include "spindle/error.h"
#include "spindle/support/process_limits.h"

namespace spindle {

std::optional<ImageFormat> formatForPath(const std::string& path) {
  const size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || path.find('/', dot) != std::string::npos) return std::nullopt;
  std::string ext = path.substr(dot + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext == "exr") return ImageFormat::Exr;
  if (ext == "png") return ImageFormat::Png;
  return std::nullopt;
}

float linearToSrgb(float v) { return srgb::encode(v); }

void writeImage(const std::string& path, ImageFormat format, const Framebuffer& fb, const RenderSettings& settings,
                const FrameMetadata& meta, int threads, RowProgress* rows) {
  try {
    if (format == ImageFormat::Png) writePng(path, fb, settings, meta, rows);
    else writeExr(path, fb, settings, meta, threads, rows);
  } catch (const std::bad_alloc&) {
    throw ResourceError("out of memory while encoding a " + std::to_string(fb.width) + "x" + std::to_string(fb.height) +
                        (format == ImageFormat::Png ? " PNG" : " EXR") + memoryLimitsNote());
  }
}

void prepareWriter(ImageFormat format, const RenderSettings& settings) {
  if (format == ImageFormat::Exr && (settings.exrCompression == "dwaa" || settings.exrCompression == "dwab")) exr_dwa_module::get();
  if (format == ImageFormat::Png && settings.color.any()) displayTransformFor(settings.color);
}

namespace {

std::shared_ptr<const DisplayTransform> makeDisplay(const ColorSettings& color, ColorProblem& problem) {
  std::shared_ptr<const DisplayTransform> made;
  modules::rethrow(image_module::get().makeDisplayTransform(color, made, problem));
  return made;
}

}  // namespace

namespace {

/// The transforms made in this process, one per settings (frames are written on their
/// own threads); the check's is kept for the writer.
struct DisplayCache {
  std::mutex mutex;
  std::map<std::string, std::shared_ptr<const DisplayTransform>> made;
  static std::string key(const ColorSettings& c) {
    return c.configPath + '\n' + c.workingSpace + '\n' + c.display + '\n' + c.view + '\n' + c.look;
  }
};

DisplayCache& displayCache() {
  static DisplayCache cache;
  return cache;
}

}  // namespace

const DisplayTransform& displayTransformFor(const ColorSettings& color) {
  DisplayCache& cache = displayCache();
  std::lock_guard lock(cache.mutex);
  std::shared_ptr<const DisplayTransform>& t = cache.made[DisplayCache::key(color)];
  if (!t) {
    ColorProblem problem;
    t = makeDisplay(color, problem);
    if (!t) throw InputError("render color: " + problem.message);
  }
  return *t;
}

void checkColorSettings(SceneDesc& scene) {
  ColorSettings& c = scene.render.color;
  if (!c.any()) return;
  ColorProblem problem;
  if (std::shared_ptr<const DisplayTransform> made = makeDisplay(c, problem)) {
    c.workingSpace = problem.workingSpace;
    DisplayCache& cache = displayCache();
    std::lock_guard lock(cache.mutex);
    cache.made.emplace(DisplayCache::key(c), std::move(made));
    return;
  }
  using Key = ColorProblem::Key;
  const auto at = [&](int line, int col) { return SourceLoc{scene.file, line, col}; };
  const SourceLoc loc = problem.key == Key::WorkingSpace && c.spaceLine ? at(c.spaceLine, c.spaceCol)
                        : problem.key == Key::Display && c.displayLine ? at(c.displayLine, c.displayCol)
                        : problem.key == Key::View && c.viewLine       ? at(c.viewLine, c.viewCol)
                        : problem.key == Key::Look && c.lookLine       ? at(c.lookLine, c.lookCol)
                                                                       : at(c.configLine, c.configCol);
  const char* key = problem.key == Key::WorkingSpace ? "working_space"
                    : problem.key == Key::Display    ? "display"
                    : problem.key == Key::View       ? "view"
                    : problem.key == Key::Look       ? "look"
                                                     : "config";
  throw SceneError(loc, std::string("render color ") + key + ": " + problem.message);
}

std::map<std::string, std::string> frameIdentity(const FrameMetadata& meta) {
  std::map<std::string, std::string> identity;
  for (const FrameAttribute& a : frameAttributes(meta))
    if (a.name.rfind("spindle:", 0) == 0 && a.name != "spindle:version") identity[a.name] = a.text;
  return identity;
}

FrameFileHeader inspectFrameFile(const std::string& path, ImageFormat format) {
  return format == ImageFormat::Png ? inspectPng(path) : inspectExr(path);
}

ImageData readImage(const std::string& path) {
  ImageData img;
  modules::rethrow(image_module::get().readImage(path, img));
  return img;
}

}  // namespace spindle
