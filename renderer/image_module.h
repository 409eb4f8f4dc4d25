#pragma once
// Spindle's image module: the OpenImageIO code (reading any image, comparing images) in
// a shared object of its own, spindle-oiio.so, that the spindle executable loads with
// dlopen only when a command reads images (`spindle diff`). Debian's OpenImageIO pulls in
// some 260 shared libraries, 0.3 s and 130 MiB at start-up; render, validate and
// transforms never load it. This header is the interface between the two sides, built
// from the same sources: no exception crosses it, and the loader checks that both sides
// agree on it before any call.
#include <cstddef>
#include <string>

#include "spindle/image_diff.h"
#include "spindle/image_io.h"

namespace spindle::image_module {

inline constexpr int kAbiVersion = 1;
inline constexpr const char* kFileName = "spindle-oiio.so";
inline constexpr const char* kEntryPoint = "spindle_image_module";
/// Overrides where the loader looks (a path to the module file).
inline constexpr const char* kPathVariable = "SPINDLE_IMAGE_MODULE";

/// How a call ended: Ok, or the error the caller rethrows (InputError, RenderError).
struct Status {
  enum Kind { Ok, Input, Render } kind = Ok;
  std::string message;
};

struct Api {
  int abiVersion;
  const char* spindleVersion;
  size_t imageDataSize, diffOptionsSize, diffReportSize;  ///< as the module was built
  Status (*readImage)(const std::string& path, ImageData& out);
  Status (*diffImages)(const std::string& pathA, const std::string& pathB, const DiffOptions& options, DiffReport& out);
};

using EntryPoint = const Api* (*)();

/// The loaded module (loaded on first use, then kept). Throws ImageModuleError when it
/// cannot be found or loaded, or was built from other sources.
const Api& get();

/// Whether this process has loaded the module (tests of start-up cost).
bool loaded();

}  // namespace spindle::image_module
