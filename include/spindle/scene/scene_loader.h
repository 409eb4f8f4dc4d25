#pragma once
/// Reads a scene file into a SceneDesc, checking everything: unknown keys, types, ranges,
/// key order. Errors are SceneError ("file:line:col: ..."); a missing file is InputError.
#include <cstdint>
#include <string>

#include "spindle/scene/scene.h"

namespace spindle {

/// The default budget of triangles per shape (validate and render's --max-triangles): a
/// mesh of 50 M triangles takes about 13 GB (profile.h's kBytesPerTriangle).
inline constexpr std::uint64_t kDefaultMaxTriangles = 50'000'000;

/// What the loader refuses beyond its checks of the file itself.
struct LoadLimits {
  /// A shape whose mesh would have more triangles is an error (before anything is
  /// meshed); its tolerance or segments are at fault, or the budget is to be raised.
  std::uint64_t maxTrianglesPerShape = kDefaultMaxTriangles;
};

SceneDesc loadSceneFile(const std::string& path, const LoadLimits& limits = {});

/// `name` is used in error messages in place of a file path.
SceneDesc loadSceneFromString(const std::string& text, const std::string& name = "<string>", const LoadLimits& limits = {});

}  // namespace spindle
