#pragma once
// Filtered, mip-mapped image lookups for the kernels' packets: OpenImageIO's
// TextureSystem (tile cache, on-demand loading, automatic mip levels for plain images),
// in the image module (oiio_textures.cpp); this interface holds no OpenImageIO type.
// Lookups are pure functions of the file and the coordinates: the same values for any
// thread and any order of lookups.
#include <cstdint>
#include <string>

#include "spindle/scene/scene.h"

namespace spindle {

/// What a texture file holds.
struct TextureFileInfo {
  int width = 0, height = 0, channels = 0;
  bool floating = false;  ///< half or float data (auto colour space: linear); else 8 or 16-bit (sRGB)
};

/// The texture system's work so far (render --stats).
struct TextureStats {
  std::uint64_t lookups = 0;   ///< points looked up
  std::uint64_t bytesRead = 0; ///< from files
  int filesOpen = 0;
};

/// The lanes of a packet, as the lookups take them.
constexpr int kTextureBatch = 16;

class TextureSet {
 public:
  virtual ~TextureSet() = default;
  /// Opens `path` for lookups: its index, or -1 with `error` set (missing, not an image).
  virtual int open(const std::string& path, TextureFileInfo& info, std::string& error) = 0;
  /// Lookups of the lanes whose bit is set in `mask`: `channels` channels (1 to 4) into
  /// out[channel * kTextureBatch + lane], at the texture coordinates (s, t), (0, 0) the
  /// image's top-left corner, with the derivatives of (s, t) across a pixel (the filter's
  /// footprint); with `dds` and `ddt`, the results' derivatives along s and t too (the
  /// same layout). False when the file cannot be read (`error` says why).
  virtual bool lookup(int texture, TextureWrap wrap, std::uint32_t mask, const float* s, const float* t, const float* dsdx,
                      const float* dtdx, const float* dsdy, const float* dtdy, int channels, float* out, std::string& error,
                      float* dds = nullptr, float* ddt = nullptr) const = 0;
  virtual TextureStats stats() const = 0;
};

}  // namespace spindle
