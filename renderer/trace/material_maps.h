#pragma once
// The materials' image maps, render-ready: each textured parameter's texture in the
// scene's texture system (image/texture_set.h), its placement in (u, v) and how its
// values are read; each material's normal or bump map. Made once per Renderer
// (makeMaterialMaps); the decoder looks them up where a packet hits the material
// (surface_textures.cpp).
#include <cstdint>
#include <memory>
#include <vector>

#include "image/texture_set.h"
#include "spindle/scene/scene.h"

namespace spindle {

/// One texture as a lookup reads it.
struct TextureBinding {
  int texture = -1;         // in the TextureSet
  int channels = 1;         // read: 3 (colour) or 1 (a scalar, or a grey image as a colour)
  bool color = false;       // of a colour parameter (1 channel read: grey)
  bool srgb = false;        // decode sRGB after the filter
  float su = 1, sv = 1, ou = 0, ov = 0, cosR = 1, sinR = 0;  // (s, t) = R · (su u, sv v) + (ou, ov)
  TextureWrap wrap = TextureWrap::Periodic;
  glm::vec3 mean{0};        // the image's mean (as read): direct-light shadows through textured glass
};

/// The value slots of the textured parameters, one float each, colours three
/// (MaterialParam's order).
inline constexpr int kParamSlots = 22;
inline constexpr int kParamSlot[static_cast<int>(MaterialParam::Count)] = {0, 1, 4, 5, 6, 7, 10, 11, 12, 13, 16, 17, 20, 21};
constexpr int paramSlot(MaterialParam p) { return kParamSlot[static_cast<int>(p)]; }

struct MaterialMaps {
  struct Param {
    MaterialParam param;
    TextureBinding binding;
  };
  std::vector<Param> params;
  bool normalMap = false, bumpMap = false;
  TextureBinding surface;  // the normal or bump map
  float strength = 1;      // normal_map strength, or bump height (scene units per unit of the map)
  bool any() const { return !params.empty() || normalMap || bumpMap; }
};

/// A scene's maps: its texture system (null when no material has a map), per material
/// (the scene's, then the default) its maps.
struct SceneMaps {
  std::unique_ptr<TextureSet> textures;
  std::vector<MaterialMaps> materials;
  double openSeconds = 0;  // loading OpenImageIO and opening the files
};

/// Opens every material's textures through the image module (OpenImageIO, loaded only
/// here and only for a scene with textures). Throws SceneError at the texture's key for a
/// file that is missing, unreadable or of channels its parameter cannot take; ModuleError
/// when the module is missing.
SceneMaps makeSceneMaps(const SceneDesc& scene);

/// set.lookup of binding b's texture (TextureSet::lookup's arguments), throwing RenderError
/// when it fails (a file changed or gone under a render: that frame fails). Out of the
/// kernels, which hold no strings.
void lookupTexture(const TextureSet& set, const TextureBinding& b, std::uint32_t mask, const float* s, const float* t, const float* dsdx,
                   const float* dtdx, const float* dsdy, const float* dtdy, float* out, float* dds, float* ddt);

/// `desc` with each textured parameter at its texture's mean: the material's constants
/// (what the lanes' lookups then replace), its lobes, and its shadow under `direct`.
MaterialDesc materialAtMeans(const MaterialDesc& desc, const MaterialMaps& maps);

}  // namespace spindle
