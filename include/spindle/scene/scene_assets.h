#pragma once
/// The files a scene reads besides itself: its textures and its environment map. Their
/// paths (as written; --path-map maps them) are relative to the scene file's folder
/// unless absolute, and their bytes count towards the scene's identity: a frame's header
/// carries one hash of the scene file and of them (a changed texture makes its frames
/// stale for `spindle check` and --skip-existing).
#include <string>
#include <vector>

#include "spindle/error.h"
#include "spindle/scene/scene.h"

namespace spindle {

/// One image file a scene reads.
struct SceneAsset {
  std::string path;  ///< resolved (resolveAssetPath)
  SourceLoc loc;     ///< where the scene names it
  bool color = false;  ///< read as a colour (a material's colour parameter, the environment)
  bool environment = false;
  std::string what;    ///< "material 'glaze' base_color", "environment": for messages
};

/// `path` as the scene means it: as it is when absolute, else relative to the folder of
/// the scene's file.
std::string resolveAssetPath(const SceneDesc& scene, const std::string& path);

/// Every image the scene reads, in the file's order: each material's textures (its
/// parameters', then its normal or bump map), then the environment's.
std::vector<SceneAsset> sceneAssets(const SceneDesc& scene);

/// Folds each asset's bytes into scene.contentHash (FNV-1a, in sceneAssets' order).
/// Throws SceneError at the asset's key when a file is missing or unreadable (exit 2).
void hashSceneAssets(SceneDesc& scene);

}  // namespace spindle
