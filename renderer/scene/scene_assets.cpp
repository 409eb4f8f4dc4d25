#include "spindle/scene/scene_assets.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace spindle {

std::string resolveAssetPath(const SceneDesc& scene, const std::string& path) {
  const std::filesystem::path p(path);
  if (p.is_absolute() || scene.file.empty()) return path;
  const std::filesystem::path folder = std::filesystem::path(scene.file).parent_path();
  return folder.empty() ? path : (folder / p).string();
}

std::vector<SceneAsset> sceneAssets(const SceneDesc& scene) {
  std::vector<SceneAsset> assets;
  for (const MaterialDesc& m : scene.materials) {
    const std::string what = "material '" + m.name + "' ";
    for (const MaterialTexture& t : m.textures)
      assets.push_back({resolveAssetPath(scene, t.texture.path), t.texture.loc, materialParamIsColor(t.param), false, what + materialParamKey(t.param)});
    if (m.normalMap) assets.push_back({resolveAssetPath(scene, m.normalMap->path), m.normalMap->loc, true, false, what + "normal_map"});
    if (m.bumpMap) assets.push_back({resolveAssetPath(scene, m.bumpMap->path), m.bumpMap->loc, false, false, what + "bump"});
  }
  if (scene.environment.enabled)
    assets.push_back({resolveAssetPath(scene, scene.environment.path), scene.environment.loc, true, true, "environment"});
  return assets;
}

void hashSceneAssets(SceneDesc& scene) {
  std::uint64_t h = scene.contentHash;
  std::vector<char> buffer(1 << 20);
  for (const SceneAsset& a : sceneAssets(scene)) {
    std::error_code ec;
    if (std::filesystem::is_directory(a.path, ec)) throw SceneError(a.loc, a.what + ": '" + a.path + "' is a directory, not an image");
    std::ifstream in(a.path, std::ios::binary);
    if (!in) throw SceneError(a.loc, a.what + ": cannot open image '" + a.path + "': " + std::strerror(errno));
    // FNV-1a over the file's name as the scene gives it and its bytes: a texture
    // swapped for another changes the hash, and so does the same bytes moved to another
    // parameter's file.
    for (unsigned char c : a.path.substr(a.path.find_last_of('/') + 1)) h = (h ^ c) * 1099511628211ull;
    while (in) {
      in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
      const std::streamsize got = in.gcount();
      for (std::streamsize i = 0; i < got; ++i) h = (h ^ static_cast<unsigned char>(buffer[static_cast<size_t>(i)])) * 1099511628211ull;
    }
    if (in.bad()) throw SceneError(a.loc, a.what + ": cannot read image '" + a.path + "'");
  }
  // The OpenColorIO config too: another view or look changes every PNG. (Not the LUT
  // files it may name.)
  if (scene.render.color.any()) {
    const ColorSettings& c = scene.render.color;
    const SourceLoc loc{scene.file, c.configLine, c.configCol};
    const std::string& path = c.configPath;
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) throw SceneError(loc, "render color config: '" + path + "' is a directory, not an OpenColorIO config");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw SceneError(loc, "render color config: cannot open '" + path + "': " + std::strerror(errno));
    while (in) {
      in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
      const std::streamsize got = in.gcount();
      for (std::streamsize i = 0; i < got; ++i) h = (h ^ static_cast<unsigned char>(buffer[static_cast<size_t>(i)])) * 1099511628211ull;
    }
    if (in.bad()) throw SceneError(loc, "render color config: cannot read '" + path + "'");
  }
  scene.contentHash = h;
}

}  // namespace spindle
