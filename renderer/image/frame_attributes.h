#pragma once
// The header attributes every frame file carries, whatever its format: where it came from
// (frame, time, samples, seed, scene hash, version) and a fixed date, so that the same
// frame gives the same bytes. exr_file.cpp and png_file.cpp write them.
#include <string>
#include <vector>

#include "spindle/image/image_io.h"

namespace spindle {

/// OpenImageIO's DateTime form; EXR stores it as `capDate`, PNG as its tIME chunk.
inline constexpr const char* kFixedDateTime = "2000:01:01 00:00:00";

struct FrameAttribute {
  enum class Kind { Int, Float, String } kind;
  std::string name;
  int intValue = 0;
  float floatValue = 0;
  std::string text;  ///< the value as text (for String, the value itself)
};

/// Software, spindle:version, spindle:frame, spindle:time, spindle:samples, spindle:seed,
/// spindle:scene_hash, in that order.
std::vector<FrameAttribute> frameAttributes(const FrameMetadata& meta);

}  // namespace spindle
