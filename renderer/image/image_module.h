#pragma once
// The image module, spindle-oiio.so (module_loader.h): OpenImageIO reads any image and
// compares images, and makes previews. Debian's OpenImageIO pulls in some 260 shared libraries, 0.3 s and
// 130 MiB at start-up: only `spindle diff`, `spindle preview`, `render --preview`, scenes with
// textures or an environment map (and tests reading frames back) load it.
#include <cstdint>
#include <optional>
#include <string>

#include <memory>

#include "image/display_transform.h"
#include "image/module_loader.h"
#include "spindle/support/process_limits.h"
#include "image/preview_job.h"
#include "spindle/image/image_diff.h"
#include "spindle/image/image_io.h"

namespace spindle::image_module {

inline constexpr const char* kFileName = "spindle-oiio.so";
inline constexpr const char* kEntryPoint = "spindle_image_module";
inline constexpr int kAbiVersion = 6;  // 2: ModuleStatus carries an error number; 3: reports, previews; 4: ImageData::floating; 5: display transforms; 6: image criteria, z-test

struct Api {
  modules::ModuleHeader header;
  size_t imageDataSize, diffOptionsSize, diffReportSize, previewJobSize, previewMadeSize;  ///< as the module was built
  modules::ModuleStatus (*readImage)(const std::string& path, ImageData& out);
  modules::ModuleStatus (*diffImages)(const std::string& pathA, const std::string& pathB, const DiffOptions& options,
                                      DiffReport& out);
  modules::ModuleStatus (*makePreview)(const PreviewJob& job, PreviewMade& out);
  size_t colorSettingsSize;
  /// render.color's display transform, or in `problem` why it cannot be made.
  modules::ModuleStatus (*makeDisplayTransform)(const ColorSettings& color, std::shared_ptr<const DisplayTransform>& out,
                                                ColorProblem& problem);
};

inline constexpr const char* kPurpose = "OpenImageIO, which reading images needs";

/// Throws ModuleError when the module is nowhere to be found; loads nothing.
inline void requirePresent() { modules::requirePresent(kFileName, kPurpose); }

/// What loading the module needs beyond what the process has: OpenImageIO's 260 libraries
/// (one of them, log4cplus, starts a thread pool while it loads), measured under
/// ulimit -v (address space) and as resident memory (a cgroup's limit).
inline constexpr std::uint64_t kAddressSpaceNeeded = 520ull << 20, kResidentNeeded = 160ull << 20;

/// Throws ResourcesTooSmall (exit 78) when a memory limit in force leaves less than the
/// module needs to load: under too tight a limit the loader fails in ways that say
/// nothing of memory (a library "failed to map segment", a thread pool that ends the
/// process or waits forever for a thread that never started).
inline void requireRoomToLoad() {
  const std::optional<MemoryLimit> limit = memoryLimit();
  if (!limit) return;
  const bool addressSpace = limit->what.rfind("ulimit", 0) == 0;
  const std::uint64_t need = addressSpace ? kAddressSpaceNeeded : kResidentNeeded;
  if (limit->headroom() >= need) return;
  throw ResourcesTooSmall(std::string("loading ") + kFileName + " (" + kPurpose + ") needs about " + memorySizeText(need) +
                          " more memory than this process has mapped (" + memorySizeText(limit->used) + "), and " + limit->what +
                          " allows " + memorySizeText(limit->bytes) + ": ask for " + memorySizeText(limit->used + need) + " or more");
}

/// The module's functions, loading it on first use; throws ModuleError when it cannot,
/// ResourcesTooSmall when a memory limit leaves no room to load it.
inline const Api& get() {
  static const bool room = (requireRoomToLoad(), true);  // (once: a throw is tried again next time)
  (void)room;
  const auto& api = *static_cast<const Api*>(
      modules::load(kFileName, kEntryPoint, kAbiVersion, sizeof(Api), kPurpose));
  if (api.imageDataSize != sizeof(ImageData) || api.diffOptionsSize != sizeof(DiffOptions) ||
      api.diffReportSize != sizeof(DiffReport) || api.previewJobSize != sizeof(PreviewJob) || api.previewMadeSize != sizeof(PreviewMade) ||
      api.colorSettingsSize != sizeof(ColorSettings))
    throw ModuleError(std::string(kFileName) + " was built from other Spindle sources (rebuild both)");
  return api;
}

}  // namespace spindle::image_module
