#include "trace/material_maps.h"

#include <chrono>
#include <cmath>
#include <map>
#include <tuple>

#include "image/image_module.h"
#include "image/srgb_curve.h"
#include "spindle/error.h"
#include "spindle/scene/scene_assets.h"
#include "spindle/support/constants.h"

namespace spindle {

namespace {

/// The images read so far: each (file, channels, sRGB) once. An image that `reuse` (the
/// maps of the frame before) holds is taken from it, not read again: every still one,
/// and an animated file that the frame before read too (another texture's, offset).
struct ImageReader {
  const SceneDesc& scene;
  SceneMaps& maps;
  int frame;
  SceneMaps* reuse;
  std::map<std::tuple<std::string, int, bool>, int> read;
  std::map<std::string, ImageData> files;

  const ImageData& file(const std::string& path, const TextureDesc& t, const std::string& what) {
    auto it = files.find(path);
    if (it != files.end()) return it->second;
    ImageData img;
    const modules::ModuleStatus status = image_module::get().readImage(path, img);
    if (status.kind != modules::ModuleStatus::Ok) throw SceneError(t.loc, what + ": cannot read texture '" + path + "': " + status.message);
    ++maps.files;
    return files.emplace(path, std::move(img)).first->second;
  }

  /// The index in maps.images of `t`'s image for a parameter that reads a colour (3
  /// channels, or a grey image's 1), normals (3), or a scalar (the first channel).
  int image(const TextureDesc& t, bool color, bool normals, const std::string& what, bool& grey) {
    const std::string path = assetFileAt(scene, t.path, t.animated, t.frameOffset, frame, t.loc);
    // What the file holds: from the frame before when it read the file, else the file's.
    SceneMaps::FileShape shape;
    const auto known = reuse ? reuse->fileShapes.find(path) : maps.fileShapes.end();
    if (reuse && known != reuse->fileShapes.end()) {
      shape = known->second;
    } else {
      const ImageData& img = file(path, t, what);
      shape = {static_cast<int>(img.channels.size()), img.width, img.height, img.floating};
    }
    maps.fileShapes[path] = shape;
    const int n = shape.channels;
    if (normals && n < 3)
      throw SceneError(t.loc, what + ": texture '" + path + "' has " + std::to_string(n) + " channel(s); a normal map needs 3 (x, y, z as red, green, blue)");
    if (color && n == 2) throw SceneError(t.loc, what + ": texture '" + path + "' has 2 channels; a colour needs 1 (grey), 3 or 4 (RGB, RGBA)");
    if (n < 1 || shape.width <= 0 || shape.height <= 0) throw SceneError(t.loc, what + ": texture '" + path + "' has no pixels");
    const int channels = (color || normals) && n >= 3 ? 3 : 1;
    grey = color && channels == 1;
    const bool srgb = color && (t.colorspace == TextureColorspace::Srgb || (t.colorspace == TextureColorspace::Auto && !shape.floating));
    const auto key = std::make_tuple(path, channels, srgb);
    if (auto it = read.find(key); it != read.end()) return it->second;
    const int index = static_cast<int>(maps.images.size());
    read.emplace(key, index);
    maps.sources.push_back({path, channels, srgb});
    if (reuse)
      for (size_t j = 0; j < reuse->sources.size(); ++j) {
        const SceneMaps::Source& s = reuse->sources[j];
        if (s.file == path && s.channels == channels && s.srgb == srgb && !reuse->images[j].levels.empty()) {
          maps.images.push_back(std::move(reuse->images[j]));
          return index;
        }
      }
    const ImageData& img = file(path, t, what);
    // R, G, B by name where the file names them so, else its first channels.
    int ch[3] = {0, channels == 3 ? 1 : 0, channels == 3 ? 2 : 0};
    if (channels == 3 && img.channel("R") >= 0 && img.channel("G") >= 0 && img.channel("B") >= 0)
      ch[0] = img.channel("R"), ch[1] = img.channel("G"), ch[2] = img.channel("B");
    const size_t w = static_cast<size_t>(img.width), h = static_cast<size_t>(img.height), c = static_cast<size_t>(channels);
    std::vector<float> texels;
    texels.reserve(pyramidFloats(img.width, img.height, channels));  // (its levels grow in place)
    texels.resize(w * h * c);
    for (size_t y = 0; y < h; ++y)
      for (size_t x = 0; x < w; ++x)
        for (size_t k = 0; k < c; ++k) {
          float v = img.at(static_cast<int>(x), static_cast<int>(y), ch[k]);
          v = std::isfinite(v) ? v : 0.0f;
          texels[(y * w + x) * c + k] = srgb ? srgb::decode(std::min(std::max(v, 0.0f), 1.0f)) : v;
        }
    maps.images.push_back(makeTextureImage(img.width, img.height, channels, std::move(texels)));
    return index;
  }

  TextureBinding bind(const TextureDesc& t, bool color, bool normals, const std::string& what) {
    TextureBinding b;
    bool grey = false;
    b.image = image(t, color, normals, what, grey);
    b.color = color;
    b.su = static_cast<float>(t.uvScale.x), b.sv = static_cast<float>(t.uvScale.y);
    b.ou = static_cast<float>(t.uvOffset.x), b.ov = static_cast<float>(t.uvOffset.y);
    const double r = t.uvRotation * kPi / 180;
    b.cosR = static_cast<float>(std::cos(r)), b.sinR = static_cast<float>(std::sin(r));
    b.wrap = t.wrap;
    b.mean = maps.images[static_cast<size_t>(b.image)].mean;
    return b;
  }
};

}  // namespace

size_t SceneMaps::bytes() const {
  size_t n = 0;
  for (const TextureImage& i : images) n += i.bytes();
  return n;
}

SceneMaps makeSceneMaps(const SceneDesc& scene, int frame, SceneMaps* reuse) {
  SceneMaps maps;
  maps.materials.resize(scene.materials.size() + 1);  // (the default material has none)
  bool any = false;
  for (const MaterialDesc& m : scene.materials) any |= !m.textures.empty() || m.normalMap || m.bumpMap;
  if (!any) return maps;
  const auto start = std::chrono::steady_clock::now();
  ImageReader reader{scene, maps, frame, reuse, {}, {}};
  for (size_t k = 0; k < scene.materials.size(); ++k) {
    const MaterialDesc& m = scene.materials[k];
    MaterialMaps& out = maps.materials[k];
    const std::string what = "material '" + m.name + "'";
    for (const MaterialTexture& t : m.textures)
      out.params.push_back({t.param, reader.bind(t.texture, materialParamIsColor(t.param), false, what + " " + materialParamKey(t.param))});
    if (m.normalMap) {
      out.normalMap = true;
      out.surface = reader.bind(*m.normalMap, false, true, what + " normal_map");
      out.strength = static_cast<float>(m.normalStrength);
    } else if (m.bumpMap) {
      out.bumpMap = true;
      out.surface = reader.bind(*m.bumpMap, false, false, what + " bump");
      out.strength = static_cast<float>(m.bumpHeight);
    }
  }
  maps.openSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return maps;
}

MaterialDesc materialAtMeans(const MaterialDesc& desc, const MaterialMaps& maps) {
  MaterialDesc d = desc;
  for (const MaterialMaps::Param& p : maps.params) {
    const glm::dvec3 mean = glm::clamp(glm::dvec3(p.binding.mean), 0.0, 1.0);
    const double x = mean.x;
    switch (p.param) {
      case MaterialParam::BaseWeight: d.baseWeight = x; break;
      case MaterialParam::BaseColor: d.baseColor = mean; break;
      case MaterialParam::BaseMetalness: d.baseMetalness = x; break;
      case MaterialParam::BaseDiffuseRoughness: d.baseDiffuseRoughness = x; break;
      case MaterialParam::SpecularWeight: d.specularWeight = x; break;
      case MaterialParam::SpecularColor: d.specularColor = mean; break;
      case MaterialParam::SpecularRoughness: d.specularRoughness = x; break;
      case MaterialParam::SpecularIor: d.specularIor = std::min(3.0, std::max(1.0, static_cast<double>(p.binding.mean.x))); break;
      case MaterialParam::TransmissionWeight: d.transmissionWeight = x; break;
      case MaterialParam::TransmissionColor: d.transmissionColor = mean; break;
      case MaterialParam::CoatWeight: d.coatWeight = x; break;
      case MaterialParam::CoatColor: d.coatColor = mean; break;
      case MaterialParam::CoatRoughness: d.coatRoughness = x; break;
      case MaterialParam::CoatIor: d.coatIor = std::min(3.0, std::max(1.0, static_cast<double>(p.binding.mean.x))); break;
      case MaterialParam::Count: break;
    }
  }
  return d;
}

}  // namespace spindle
