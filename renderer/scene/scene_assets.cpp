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

namespace {

/// Folds `path`'s bytes into the FNV-1a hash `h`; a SceneError at `loc` ("<what>: ...")
/// when it is a folder or cannot be read. `kind` names what the file should be.
void foldFile(std::uint64_t& h, const std::string& path, const SourceLoc& loc, const std::string& what, const char* kind,
              std::vector<char>& buffer) {
  if (buffer.empty()) buffer.resize(64 << 10);  // only for scenes with files: a task's fresh pages are slow
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw SceneError(loc, what + ": '" + path + "' is a directory, not " + kind);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SceneError(loc, what + ": cannot open '" + path + "': " + std::strerror(errno));
  while (in) {
    in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    const std::streamsize got = in.gcount();
    for (std::streamsize i = 0; i < got; ++i) h = (h ^ static_cast<unsigned char>(buffer[static_cast<size_t>(i)])) * 1099511628211ull;
  }
  if (in.bad()) throw SceneError(loc, what + ": cannot read '" + path + "'");
}

}  // namespace

void hashSceneAssets(SceneDesc& scene) {
  std::uint64_t h = scene.contentHash;
  std::vector<char> buffer;
  for (const SceneAsset& a : sceneAssets(scene)) {
    // FNV-1a over the file's name as the scene gives it and its bytes: a texture
    // swapped for another changes the hash, and so does the same bytes moved to another
    // parameter's file.
    for (unsigned char c : a.path.substr(a.path.find_last_of('/') + 1)) h = (h ^ c) * 1099511628211ull;
    foldFile(h, a.path, a.loc, a.what, "an image", buffer);
  }
  // The OpenColorIO config too: another view or look changes every PNG. (Not the LUT
  // files it may name.)
  if (const ColorSettings& c = scene.render.color; c.any())
    foldFile(h, c.configPath, SourceLoc{scene.file, c.configLine, c.configCol}, "render color config", "an OpenColorIO config", buffer);
  scene.contentHash = h;
}

}  // namespace spindle
