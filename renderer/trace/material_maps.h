#pragma once
// The materials' image maps, render-ready: each textured parameter's image (a mip
// pyramid, texture_image.h) and its placement in (u, v); each material's normal or bump
// map. Made once per Renderer (makeSceneMaps); the decoder looks them up where a packet
// hits the material (surface_textures.cpp).
#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "trace/texture_image.h"
#include "spindle/scene/scene.h"

namespace spindle {

/// One texture as a lookup reads it.
struct TextureBinding {
  int image = -1;           // in SceneMaps::images
  bool color = false;       // of a colour parameter (a grey image reads as grey)
  float su = 1, sv = 1, ou = 0, ov = 0, cosR = 1, sinR = 0;  // (s, t) = R · (su u, sv v) + (ou, ov)
  TextureWrap wrap = TextureWrap::Periodic;
  glm::vec3 mean{0};        // the image's mean (linear): a textured parameter's constant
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
};

/// A scene's maps at one frame: its images (each file once per way it is read), per
/// material (the scene's, then the default) its maps.
struct SceneMaps {
  std::vector<TextureImage> images;
  std::vector<MaterialMaps> materials;
  int files = 0;           // read by the makeSceneMaps that made these
  double openSeconds = 0;  // its time: loading OpenImageIO, reading the files, making the pyramids
  size_t bytes() const;

  // Where each image came from, and what each file holds: another frame's maps take the
  // images of the files they share over from these instead of reading them again.
  struct Source {
    std::string file;
    int channels = 0;
    bool srgb = false;
  };
  struct FileShape {
    int channels = 0, width = 0, height = 0;
    bool floating = false;
  };
  std::vector<Source> sources;  // per image
  std::map<std::string, FileShape> fileShapes;
};

/// Reads every material's textures through the image module (OpenImageIO, loaded only
/// here and only for a scene with textures): linear (sRGB decoded where the colour space
/// says so), as mip pyramids. Throws SceneError at the texture's key for a file that is
/// missing, unreadable or of channels its parameter cannot take; ModuleError when the
/// module is missing. An animated texture reads its file of frame `frame`; the still
/// images of `reuse` (the maps of another frame of the scene, if given) are moved from
/// it rather than read again (and so are its animated images of files this frame reads
/// too), which leaves `reuse` fit only to be dropped.
SceneMaps makeSceneMaps(const SceneDesc& scene, int frame, SceneMaps* reuse = nullptr);

/// `desc` with each textured parameter at its texture's mean: the material's constants
/// (what the lanes' lookups then replace), its lobes, and its shadow under `direct`.
MaterialDesc materialAtMeans(const MaterialDesc& desc, const MaterialMaps& maps);

}  // namespace spindle
