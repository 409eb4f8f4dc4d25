#pragma once
/// What `spindle validate` checks beyond loading: everything `render` would find wrong
/// with the scene itself, so that a scene that validates renders. Its output pattern
/// (a format Spindle writes, a '#' when there are several frames), the modules its
/// settings need, and its tracks over its frame range (a camera or a transform that is
/// not finite in some frame).
#include "spindle/scene/scene.h"

namespace spindle {

/// Frames beyond this many are sampled evenly (first and last included).
inline constexpr size_t kMaxCheckedFrames = 100000;

/// Throws SceneError (at the key at fault) or ModuleError.
void checkRenderable(const SceneDesc& scene);

}  // namespace spindle
