#pragma once
// render.color's OpenColorIO display transform: what the PNG writer applies to each row
// of scene-linear colour in place of the sRGB curve (Blender's "View Transform"). Made by
// the image module (OpenImageIO's ColorConfig, which wraps OpenColorIO), loaded only when
// a scene names a config; one per process and settings.
#include <memory>
#include <string>

#include "spindle/scene/scene.h"

namespace spindle {

class DisplayTransform {
 public:
  virtual ~DisplayTransform() = default;
  /// `pixels` RGB triples, scene-linear in the working space, to display code values
  /// (0-1, the display's transfer function applied), in place.
  virtual void apply(float* rgb, int pixels) const = 0;
};

/// What is wrong with a render.color, if anything: which key, and why.
struct ColorProblem {
  enum class Key { None, Config, WorkingSpace, Display, View, Look } key = Key::None;
  std::string message;
  std::string workingSpace;  ///< the space used: the one named, else the config's scene_linear role
};

/// The transform `color` names (color.any()), made once per process; throws InputError
/// when the config or a name in it is wrong (checkColorSettings says where first).
const DisplayTransform& displayTransformFor(const ColorSettings& color);

}  // namespace spindle
