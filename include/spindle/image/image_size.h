#pragma once
/// An image file's size as its header says, without decoding it and without
/// OpenImageIO: what the memory estimate of a scene's textures reads (render --dry-run).
#include <string>

namespace spindle {

/// An image file's size as its header says, without decoding it: PNG, OpenEXR (its data
/// window, its channels), PNM and PFM, Radiance HDR. False for another format or a
/// header that does not read (the memory estimate then leaves the file out).
struct ImageSize {
  int width = 0, height = 0, channels = 0;
};
bool readImageSize(const std::string& path, ImageSize& size);

}  // namespace spindle
