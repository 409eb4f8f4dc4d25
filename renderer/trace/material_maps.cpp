#include "trace/material_maps.h"

#include <chrono>
#include <cmath>

#include "image/image_module.h"
#include "image/srgb_curve.h"
#include "spindle/error.h"
#include "spindle/scene/scene_assets.h"
#include "spindle/support/constants.h"

namespace spindle {

namespace {

/// Opens `t` in `set` for a parameter that reads `need` channels (3: a colour, which a
/// grey image gives too; 1: a scalar, the first channel; normals: 3).
TextureBinding bind(TextureSet& set, const SceneDesc& scene, const TextureDesc& t, bool color, bool normals, const std::string& what) {
  const std::string path = resolveAssetPath(scene, t.path);
  TextureFileInfo info;
  std::string error;
  TextureBinding b;
  b.texture = set.open(path, info, error);
  if (b.texture < 0) throw SceneError(t.loc, what + ": cannot read texture '" + path + "': " + error);
  if (normals && info.channels < 3)
    throw SceneError(t.loc, what + ": texture '" + path + "' has " + std::to_string(info.channels) +
                                " channel(s); a normal map needs 3 (x, y, z as red, green, blue)");
  if (color && info.channels == 2)
    throw SceneError(t.loc, what + ": texture '" + path + "' has 2 channels; a colour needs 1 (grey), 3 or 4 (RGB, RGBA)");
  b.color = color;
  b.channels = (color || normals) && info.channels >= 3 ? 3 : 1;
  b.srgb = color && (t.colorspace == TextureColorspace::Srgb || (t.colorspace == TextureColorspace::Auto && !info.floating));
  b.su = static_cast<float>(t.uvScale.x), b.sv = static_cast<float>(t.uvScale.y);
  b.ou = static_cast<float>(t.uvOffset.x), b.ov = static_cast<float>(t.uvOffset.y);
  const double r = t.uvRotation * kPi / 180;
  b.cosR = static_cast<float>(std::cos(r)), b.sinR = static_cast<float>(std::sin(r));
  b.wrap = t.wrap;
  // Its mean: one lookup whose footprint is the whole image (the coarsest mip level).
  alignas(64) float s[kTextureBatch], tt[kTextureBatch], one[kTextureBatch], zero[kTextureBatch], out[3 * kTextureBatch];
  for (int i = 0; i < kTextureBatch; ++i) s[i] = tt[i] = 0.5f, one[i] = 1, zero[i] = 0;
  if (!set.lookup(b.texture, TextureWrap::Periodic, 1u, s, tt, one, zero, zero, one, b.channels, out, error))
    throw SceneError(t.loc, what + ": cannot read texture '" + path + "': " + error);
  for (int c = 0; c < 3; ++c) {
    const float v = out[(b.channels == 3 ? c : 0) * kTextureBatch];
    b.mean[c] = b.srgb ? srgb::decode(v) : v;
  }
  return b;
}

}  // namespace

SceneMaps makeSceneMaps(const SceneDesc& scene) {
  SceneMaps maps;
  maps.materials.resize(scene.materials.size() + 1);  // (the default material has none)
  bool any = false;
  for (const MaterialDesc& m : scene.materials) any |= !m.textures.empty() || m.normalMap || m.bumpMap;
  if (!any) return maps;
  const auto start = std::chrono::steady_clock::now();
  modules::rethrow(image_module::get().openTextureSet(maps.textures));
  for (size_t k = 0; k < scene.materials.size(); ++k) {
    const MaterialDesc& m = scene.materials[k];
    MaterialMaps& out = maps.materials[k];
    const std::string what = "material '" + m.name + "'";
    for (const MaterialTexture& t : m.textures)
      out.params.push_back({t.param, bind(*maps.textures, scene, t.texture, materialParamIsColor(t.param), false,
                                          what + " " + materialParamKey(t.param))});
    if (m.normalMap) {
      out.normalMap = true;
      out.surface = bind(*maps.textures, scene, *m.normalMap, false, true, what + " normal_map");
      out.strength = static_cast<float>(m.normalStrength);
    } else if (m.bumpMap) {
      out.bumpMap = true;
      out.surface = bind(*maps.textures, scene, *m.bumpMap, false, false, what + " bump");
      out.strength = static_cast<float>(m.bumpHeight);
    }
  }
  maps.openSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return maps;
}

void lookupTexture(const TextureSet& set, const TextureBinding& b, std::uint32_t mask, const float* s, const float* t, const float* dsdx,
                   const float* dtdx, const float* dsdy, const float* dtdy, float* out, float* dds, float* ddt) {
  std::string error;
  if (!set.lookup(b.texture, b.wrap, mask, s, t, dsdx, dtdx, dsdy, dtdy, b.channels, out, error, dds, ddt))
    throw RenderError("texture lookup failed: " + error);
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
