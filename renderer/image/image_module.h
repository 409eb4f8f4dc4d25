#pragma once
// The image module, spindle-oiio.so (module_loader.h): OpenImageIO reads any image and
// compares images, and makes previews. Debian's OpenImageIO pulls in some 260 shared libraries, 0.3 s and
// 130 MiB at start-up: only `spindle diff`, `spindle preview`, `render --preview`, scenes with
// textures or an environment map (and tests reading frames back) load it.
#include "image/module_loader.h"
#include "image/preview_job.h"
#include "spindle/image/image_diff.h"
#include "spindle/image/image_io.h"

namespace spindle::image_module {

inline constexpr const char* kFileName = "spindle-oiio.so";
inline constexpr const char* kEntryPoint = "spindle_image_module";
inline constexpr int kAbiVersion = 4;  // 2: ModuleStatus carries an error number; 3: reports, previews; 4: ImageData::floating

struct Api {
  modules::ModuleHeader header;
  size_t imageDataSize, diffOptionsSize, diffReportSize, previewJobSize, previewMadeSize;  ///< as the module was built
  modules::ModuleStatus (*readImage)(const std::string& path, ImageData& out);
  modules::ModuleStatus (*diffImages)(const std::string& pathA, const std::string& pathB, const DiffOptions& options,
                                      DiffReport& out);
  modules::ModuleStatus (*makePreview)(const PreviewJob& job, PreviewMade& out);
};

inline constexpr const char* kPurpose = "OpenImageIO, which reading images needs";

/// Throws ModuleError when the module is nowhere to be found; loads nothing.
inline void requirePresent() { modules::requirePresent(kFileName, kPurpose); }

/// The module's functions, loading it on first use; throws ModuleError when it cannot.
inline const Api& get() {
  const auto& api = *static_cast<const Api*>(
      modules::load(kFileName, kEntryPoint, kAbiVersion, sizeof(Api), kPurpose));
  if (api.imageDataSize != sizeof(ImageData) || api.diffOptionsSize != sizeof(DiffOptions) ||
      api.diffReportSize != sizeof(DiffReport) || api.previewJobSize != sizeof(PreviewJob) || api.previewMadeSize != sizeof(PreviewMade))
    throw ModuleError(std::string(kFileName) + " was built from other Spindle sources (rebuild both)");
  return api;
}

}  // namespace spindle::image_module
