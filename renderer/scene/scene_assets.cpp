#include "spindle/scene/scene_assets.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include "spindle/support/frame_pattern.h"

namespace spindle {

std::string resolveAssetPath(const SceneDesc& scene, const std::string& path) {
  const std::filesystem::path p(path);
  if (p.is_absolute() || scene.file.empty()) return path;
  const std::filesystem::path folder = std::filesystem::path(scene.file).parent_path();
  return folder.empty() ? path : (folder / p).string();
}

std::string SceneAsset::fileAt(int frame) const {
  if (!animated) return path;
  const long long number = static_cast<long long>(frame) + frameOffset;
  if (number < std::numeric_limits<int>::min() || number > std::numeric_limits<int>::max())
    throw SceneError(loc, what + ": frame " + std::to_string(frame) + " + frame_offset " + std::to_string(frameOffset) +
                              " is past the largest frame number a file can have");
  return expandOutputPattern(path, static_cast<int>(number));
}

std::string assetFileAt(const SceneDesc& scene, const std::string& path, bool animated, int frameOffset, int frame, const SourceLoc& loc) {
  SceneAsset a;
  a.path = resolveAssetPath(scene, path), a.animated = animated, a.frameOffset = frameOffset, a.loc = loc, a.what = "texture";
  return a.fileAt(frame);
}

std::vector<SceneAsset> sceneAssets(const SceneDesc& scene) {
  std::vector<SceneAsset> assets;
  auto add = [&](const std::string& path, bool animated, int frameOffset, const SourceLoc& loc, bool color, bool environment, std::string what) {
    assets.push_back({resolveAssetPath(scene, path), loc, color, environment, std::move(what), animated, frameOffset});
  };
  for (const MaterialDesc& m : scene.materials) {
    const std::string what = "material '" + m.name + "' ";
    for (const MaterialTexture& t : m.textures)
      add(t.texture.path, t.texture.animated, t.texture.frameOffset, t.texture.loc, materialParamIsColor(t.param), false, what + materialParamKey(t.param));
    if (m.normalMap) {
      add(m.normalMap->path, m.normalMap->animated, m.normalMap->frameOffset, m.normalMap->loc, true, false, what + "normal_map");
      assets.back().normals = true;
    }
    if (m.bumpMap) add(m.bumpMap->path, m.bumpMap->animated, m.bumpMap->frameOffset, m.bumpMap->loc, false, false, what + "bump");
  }
  if (const EnvironmentDesc& e = scene.environment; e.enabled) add(e.path, e.animated, e.frameOffset, e.loc, true, true, "environment");
  return assets;
}

bool hasAnimatedAssets(const SceneDesc& scene) {
  for (const SceneAsset& a : sceneAssets(scene))
    if (a.animated) return true;
  return false;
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

/// FNV-1a over the file's name as the scene gives it and its bytes: a texture swapped
/// for another changes the hash, and so does the same bytes moved to another parameter's
/// file.
void foldAsset(std::uint64_t& h, const std::string& file, const SceneAsset& a, std::vector<char>& buffer) {
  for (unsigned char c : file.substr(file.find_last_of('/') + 1)) h = (h ^ c) * 1099511628211ull;
  foldFile(h, file, a.loc, a.what, "an image", buffer);
}

}  // namespace

void hashSceneAssets(SceneDesc& scene) {
  std::uint64_t h = scene.contentHash;
  std::vector<char> buffer;
  for (const SceneAsset& a : sceneAssets(scene))
    if (!a.animated) foldAsset(h, a.path, a, buffer);
  // The OpenColorIO config too: another view or look changes every PNG. (Not the LUT
  // files it may name.)
  if (const ColorSettings& c = scene.render.color; c.any())
    foldFile(h, c.configPath, SourceLoc{scene.file, c.configLine, c.configCol}, "render color config", "an OpenColorIO config", buffer);
  scene.contentHash = h;
}

std::uint64_t frameContentHash(const SceneDesc& scene, int frame) {
  std::uint64_t h = scene.contentHash;
  std::vector<char> buffer;
  for (const SceneAsset& a : sceneAssets(scene))
    if (a.animated) foldAsset(h, a.fileAt(frame), a, buffer);
  return h;
}

}  // namespace spindle
