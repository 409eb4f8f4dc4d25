// Textures: `{texture: FILE, uv_scale, uv_offset, uv_rotation, wrap, colorspace}` where a
// material parameter takes a value, and the environment's lat-long map
// (scenes/README.md, "Textures", "Environment light").
#include "scene/schema/scene_reader.h"

#include "spindle/support/frame_pattern.h"

namespace spindle {

namespace {

struct ParamInfo {
  const char* key;
  bool color;
};
constexpr ParamInfo kParams[] = {
    {"base_weight", false},         {"base_color", true},          {"base_metalness", false}, {"base_diffuse_roughness", false},
    {"specular_weight", false},     {"specular_color", true},      {"specular_roughness", false}, {"specular_ior", false},
    {"transmission_weight", false}, {"transmission_color", true},  {"coat_weight", false},    {"coat_color", true},
    {"coat_roughness", false},      {"coat_ior", false}};
static_assert(sizeof kParams / sizeof kParams[0] == static_cast<size_t>(MaterialParam::Count), "a key per MaterialParam");

}  // namespace

const char* materialParamKey(MaterialParam p) { return kParams[static_cast<size_t>(p)].key; }
bool materialParamIsColor(MaterialParam p) { return kParams[static_cast<size_t>(p)].color; }

void SceneReader::frameToken(const YamlNode& n, const YamlNode& file, const std::string& path, const std::string& what, bool& animated,
                             int& frameOffset) const {
  // A frame token in the file's name makes it a sequence of images, one per frame
  // (frame N reads number N + frame_offset), as output patterns are written.
  if (const std::string problem = framePatternProblem(path); !problem.empty()) fail(file, what + ": " + problem);
  animated = hasFramePlaceholder(path);
  if (const YamlNode* o = find(n, "frame_offset")) {
    if (!animated)
      fail(*o, what + " frame_offset: the file '" + path + "' has no frame token ('#' run or %04d) for the frame number to go in");
    frameOffset = static_cast<int>(integer(*o, what + " frame_offset", -100000000, 100000000));
  }
}

TextureDesc SceneReader::texture(const YamlNode& n, const std::string& what, bool color, std::string_view extraKey) const {
  if (extraKey.empty()) map(n, what, {"texture", "uv_scale", "uv_offset", "uv_rotation", "wrap", "colorspace", "frame_offset"});
  else map(n, what, {"texture", extraKey, "uv_scale", "uv_offset", "uv_rotation", "wrap", "frame_offset"});
  TextureDesc t;
  const YamlNode& file = required(n, "texture", what);
  t.path = string(file, what + " texture");
  t.loc = loc(file);
  frameToken(n, file, t.path, what, t.animated, t.frameOffset);
  if (const YamlNode* s = find(n, "uv_scale")) {
    // A number scales both; a pair each. Not zero: the lookup would stand still.
    t.uvScale = s->isSequence() ? vec<2>(*s, what + " uv_scale") : glm::dvec2(number(*s, what + " uv_scale"));
    for (int i = 0; i < 2; ++i)
      if (!(std::abs(t.uvScale[i]) >= 1e-9 && std::abs(t.uvScale[i]) <= 1e9)) fail(*s, what + " uv_scale: each factor must be in ±[1e-9, 1e9]");
  }
  if (const YamlNode* o = find(n, "uv_offset")) {
    t.uvOffset = vec<2>(*o, what + " uv_offset");
    for (int i = 0; i < 2; ++i)
      if (!(std::abs(t.uvOffset[i]) <= 1e9)) fail(*o, what + " uv_offset: must be within ±1e9");
  }
  if (const YamlNode* r = find(n, "uv_rotation")) t.uvRotation = number(*r, what + " uv_rotation", -36000, 36000);
  if (const YamlNode* w = find(n, "wrap"))
    t.wrap = choice<TextureWrap>(*w, what + " wrap",
                                 {{"periodic", TextureWrap::Periodic}, {"clamp", TextureWrap::Clamp}, {"black", TextureWrap::Black}, {"mirror", TextureWrap::Mirror}});
  if (const YamlNode* c = find(n, "colorspace")) {
    t.colorspace = choice<TextureColorspace>(*c, what + " colorspace",
                                             {{"auto", TextureColorspace::Auto}, {"srgb", TextureColorspace::Srgb}, {"linear", TextureColorspace::Linear}});
    if (!color && t.colorspace == TextureColorspace::Srgb)
      fail(*c, what + " colorspace: srgb is for colours; a scalar parameter's texture is read as it is stored (linear)");
  }
  return t;
}

EnvironmentDesc SceneReader::environment(const YamlNode& n) const {
  map(n, "environment", {"file", "rotation", "intensity", "samples", "colorspace", "frame_offset"});
  EnvironmentDesc e;
  e.enabled = true;
  const YamlNode& file = required(n, "file", "environment");
  e.path = string(file, "environment file");
  e.loc = loc(file);
  frameToken(n, file, e.path, "environment", e.animated, e.frameOffset);
  if (const YamlNode* r = find(n, "rotation")) e.rotation = number(*r, "environment rotation", -36000, 36000);
  if (const YamlNode* i = find(n, "intensity")) e.intensity = number(*i, "environment intensity", 0, 1e6);
  if (const YamlNode* s = find(n, "samples")) e.samples = static_cast<int>(integer(*s, "environment samples", 1, 256));
  if (const YamlNode* c = find(n, "colorspace"))
    e.colorspace = choice<TextureColorspace>(*c, "environment colorspace",
                                             {{"auto", TextureColorspace::Auto}, {"srgb", TextureColorspace::Srgb}, {"linear", TextureColorspace::Linear}});
  return e;
}

}  // namespace spindle
