#pragma once
// The header attributes every frame file carries, whatever its format: where it came from
// (frame, time, samples, seed, scene hash, version) and a fixed date, so that the same
// frame gives the same bytes. exr_file.cpp and png_file.cpp write them.
#include <array>
#include <string>
#include <vector>

#include "spindle/image/image_io.h"

namespace spindle {

/// OpenImageIO's DateTime form; EXR stores it as `capDate`, PNG as its tIME chunk.
inline constexpr const char* kFixedDateTime = "2000:01:01 00:00:00";

struct FrameAttribute {
  /// M44f: `floats` row-major (16); V2f: floats[0..1]; Chromaticities: red, green, blue,
  /// white (x, y) in floats[0..7]; Rational: intValue / denominator.
  enum class Kind { Int, Float, String, M44f, V2f, Chromaticities, Rational } kind;
  std::string name;
  int intValue = 0;
  float floatValue = 0;
  std::string text;  ///< the value as text (for String, the value itself)
  std::array<float, 16> floats{};
  unsigned denominator = 1;
};

/// Software, spindle:version, spindle:frame, spindle:time, spindle:samples, spindle:seed,
/// spindle:scene_hash, in that order.
std::vector<FrameAttribute> frameAttributes(const FrameMetadata& meta);

/// What an EXR's header holds besides its layout, in order: capDate (utcOffset),
/// frameAttributes, the working space (chromaticities where its name gives them,
/// colorInteropID for an interop id, oiio:ColorSpace), the camera
/// (worldToCamera, worldToNDC, spindle:shutter), framesPerSecond, the lens (focus,
/// aperture, spindle:focalLength, spindle:filmback), each Cryptomatte layer's
/// cryptomatte/<key>/name, hash, conversion, manifest, and the user's attributes. Both
/// EXR writers (exr_file.cpp, exr_dwa.cpp) write exactly these.
std::vector<FrameAttribute> exrAttributes(const FrameMetadata& meta);

}  // namespace spindle
