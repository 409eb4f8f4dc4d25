#pragma once
/// The files a scene reads besides itself: its textures and its environment map. Their
/// paths (as written; --path-map maps them) are relative to the scene file's folder
/// unless absolute, and their bytes count towards the scene's identity: a frame's header
/// carries one hash of the scene file and of them (a changed texture makes its frames
/// stale for `spindle check` and --skip-existing).
#include <cstdint>
#include <string>
#include <vector>

#include "spindle/error.h"
#include "spindle/scene/scene.h"

namespace spindle {

/// One image file a scene reads, or one per frame (an animated texture).
struct SceneAsset {
  std::string path;  ///< resolved (resolveAssetPath); an animated asset's has its frame tokens
  SourceLoc loc;     ///< where the scene names it
  bool color = false;  ///< read as a colour (a material's colour parameter, the environment)
  bool environment = false;
  std::string what;    ///< "material 'glaze' base_color", "environment": for messages
  bool animated = false;
  int frameOffset = 0;
  bool normals = false;  ///< a normal map's (3 channels needed)

  /// The file that frame `frame` reads: `path`, or an animated asset's file of number
  /// frame + frameOffset. Throws SceneError at `loc` when that number is past an int.
  std::string fileAt(int frame) const;
};

/// `path` as the scene means it: as it is when absolute, else relative to the folder of
/// the scene's file.
std::string resolveAssetPath(const SceneDesc& scene, const std::string& path);
/// The file of `path` (a TextureDesc's or the environment's, as written) that frame
/// `frame` reads: resolved, and for an animated one its frame tokens expanded to
/// frame + frameOffset (SceneAsset::fileAt).
std::string assetFileAt(const SceneDesc& scene, const std::string& path, bool animated, int frameOffset, int frame, const SourceLoc& loc);
/// Whether any texture or the environment follows the frame.
bool hasAnimatedAssets(const SceneDesc& scene);

/// Every image the scene reads, in the file's order: each material's textures (its
/// parameters', then its normal or bump map), then the environment's.
std::vector<SceneAsset> sceneAssets(const SceneDesc& scene);

/// Folds each asset's bytes into scene.contentHash (FNV-1a, in sceneAssets' order), but
/// an animated one's: those are a frame's own (frameContentHash). Throws SceneError at
/// the asset's key when a file is missing or unreadable (exit 2).
void hashSceneAssets(SceneDesc& scene);
/// The identity of frame `frame`'s inputs: scene.contentHash with the files of the
/// animated assets that this frame reads folded in (scene.contentHash itself when there
/// are none). Throws SceneError as hashSceneAssets does.
std::uint64_t frameContentHash(const SceneDesc& scene, int frame);

}  // namespace spindle
