#pragma once
/// Reads a scene file into a SceneDesc, checking everything: unknown keys, types, ranges,
/// key order. Errors are SceneError ("file:line:col: ..."); a missing file is InputError.
#include <string>

#include "spindle/scene/scene.h"

namespace spindle {

SceneDesc loadSceneFile(const std::string& path);

/// `name` is used in error messages in place of a file path.
SceneDesc loadSceneFromString(const std::string& text, const std::string& name = "<string>");

}  // namespace spindle
