#pragma once
// The DWA module, spindle-exr-dwa.so (module_loader.h): DWAA/DWAB frames through
// OpenEXR's C++ library, since the Core (C) library of OpenEXR 3.1 cannot compress DWA.
// Linking that library costs every process 2.3 ms at start-up; only DWA frames load it.
#include "image/module_loader.h"
#include "spindle/image/framebuffer.h"
#include "spindle/image/image_io.h"

namespace spindle::exr_dwa_module {

inline constexpr const char* kFileName = "spindle-exr-dwa.so";
inline constexpr const char* kEntryPoint = "spindle_exr_dwa_module";
inline constexpr int kAbiVersion = 4;  // 2: ModuleStatus carries an error number; 3: FrameMetadata the camera; 4: Cryptomatte, parts

/// One channel of the file: float `offset` of each pixel's `components` in `buffer`, in
/// part `part` (0; with channels in part 1, the file has parts `rgba` at DWA and `data`
/// at ZIP).
struct Channel {
  const char* name;
  bool half;  ///< stored as half (else float)
  const float* buffer;
  int components, offset;
  int part;
};

struct Api {
  modules::ModuleHeader header;
  size_t framebufferSize, metadataSize;
  modules::ModuleStatus (*write)(const std::string& path, const Framebuffer& fb, const Channel* channels, int channelCount,
                                 bool dwab, const FrameMetadata& meta);
};

inline const Api& get() {
  const auto& api = *static_cast<const Api*>(modules::load(kFileName, kEntryPoint, kAbiVersion, sizeof(Api),
                                                           "OpenEXR's C++ library, which DWAA and DWAB frames need"));
  if (api.framebufferSize != sizeof(Framebuffer) || api.metadataSize != sizeof(FrameMetadata))
    throw ModuleError(std::string(kFileName) + " was built from other Spindle sources (rebuild both)");
  return api;
}

}  // namespace spindle::exr_dwa_module
