// materials: OpenPBR Surface's parameters (scenes/README.md, "materials"), or the keys of
// Spindle's first materials, read onto them by the rule documented there. A material
// uses one set or the other.
#include <algorithm>

#include "scene/schema/scene_reader.h"

namespace spindle {

namespace {

constexpr std::string_view kOldKeys[] = {"color", "specular", "roughness", "reflectivity", "emission"};

}  // namespace

MaterialDesc SceneReader::material(const std::string& name, const YamlNode& n, std::vector<std::string>& warnings) const {
  const std::string what = "material '" + name + "'";
  map(n, what, {"base_weight", "base_color", "base_metalness", "base_diffuse_roughness", "specular_weight", "specular_color",
                "specular_roughness", "specular_ior", "transmission_weight", "transmission_color", "transmission_depth",
                "coat_weight", "coat_color", "coat_roughness", "coat_ior", "emission_luminance", "emission_color",
                "geometry_thin_walled", "geometry_opacity", "normal_map", "bump", "color", "specular", "roughness", "reflectivity",
                "emission"});
  MaterialDesc m;
  m.name = name;
  m.loc = loc(n);
  // One set of keys or the other: the first of each set named in the error.
  const YamlNode *oldKey = nullptr, *newKey = nullptr;
  for (const auto& key : n.keys) {
    bool old = false;
    for (std::string_view k : kOldKeys) old |= key->text == k;
    const YamlNode*& first = old ? oldKey : newKey;
    if (!first) first = key.get();
  }
  if (oldKey && newKey)
    fail(*oldKey, what + ": '" + oldKey->text + "' is a key of the first materials and '" + newKey->text + "' (line " +
                      std::to_string(newKey->line) + ") an OpenPBR one: use one set (scenes/README.md, \"materials\", maps the first onto the second)");
  // A parameter given as a map is a texture (textures.cpp), of the parameter `param` (the
  // first materials' keys map onto OpenPBR's); the others take a value only.
  auto textured = [&](const YamlNode& v, const char* key, MaterialParam param) {
    m.textures.push_back({param, texture(v, what + " " + key, materialParamIsColor(param))});
  };
  auto plain = [&](const YamlNode& v, const char* key) {
    if (v.isMap()) fail(v, what + " " + key + ": takes a value, not a texture (textures drive the surface's colours and scalars but for emission, opacity and transmission_depth)");
  };
  auto unit = [&](const char* key, double& out, MaterialParam param = MaterialParam::Count) {
    const YamlNode* v = find(n, key);
    if (!v) return;
    if (v->isMap() && param != MaterialParam::Count) return textured(*v, key, param);
    plain(*v, key);
    out = number(*v, what + " " + key, 0, 1);
  };
  auto rgb = [&](const char* key, glm::dvec3& out, MaterialParam param) {
    if (const YamlNode* v = find(n, key)) {
      if (v->isMap()) return textured(*v, key, param);
      out = color(*v, what + " " + key);
      for (int i = 0; i < 3; ++i)
        if (out[i] > 1) {
          // (at the component as written, where the list is one of three)
          const YamlNode& at = v->isSequence() && v->items.size() == 3 ? *v->items[static_cast<size_t>(i)] : *v;
          fail(at, what + " " + key + ": components must be <= 1 (a share of the light: energy conservation); component " +
                       std::to_string(i + 1) + " is " + at.text);
        }
    }
  };
  if (oldKey) {
    // The first materials' keys, onto OpenPBR's: color → base_color; specular →
    // specular_weight (0 by default: no highlight); roughness → specular_roughness (0.5 by
    // default); reflectivity → base_metalness (a mirror of the base colour), which keeps
    // its mirror sharp: specular_roughness 0 and specular_weight 1 (OpenPBR has one
    // specular lobe for the conductor and the dielectric); emission → emission_color
    // scaled to 1 at its largest, emission_luminance that largest value.
    m.specularWeight = 0, m.specularRoughness = 0.5;
    rgb("color", m.baseColor, MaterialParam::BaseColor);
    unit("specular", m.specularWeight, MaterialParam::SpecularWeight);
    unit("roughness", m.specularRoughness, MaterialParam::SpecularRoughness);
    unit("reflectivity", m.baseMetalness, MaterialParam::BaseMetalness);
    bool mirrorMap = false;
    for (const MaterialTexture& t : m.textures) mirrorMap |= t.param == MaterialParam::BaseMetalness;
    if (m.baseMetalness > 0 || mirrorMap) {
      // (a reflectivity map keeps the rule: a sharp mirror wherever the map is above 0)
      m.specularWeight = 1, m.specularRoughness = 0;
      // The specular lobe is the mirror's now: what `specular` and `roughness` asked for
      // is not rendered, which a user who meant a rough mirror is told.
      for (const char* key : {"specular", "roughness"})
        if (const YamlNode* v = find(n, key))
          warnings.push_back(loc(*v).str() + ": " + what + ": '" + key +
                             "' has no effect beside 'reflectivity', whose mirror is sharp and takes the specular lobe (for a rough or "
                             "brushed metal use the OpenPBR keys: base_metalness, specular_roughness; scenes/README.md, \"materials\")");
      m.textures.erase(std::remove_if(m.textures.begin(), m.textures.end(),
                                      [](const MaterialTexture& t) {
                                        return t.param == MaterialParam::SpecularWeight || t.param == MaterialParam::SpecularRoughness;
                                      }),
                       m.textures.end());
    }
    surfaceMaps(n, what, m);
    if (const YamlNode* e = find(n, "emission")) {
      plain(*e, "emission");
      const glm::dvec3 c = color(*e, what + " emission");
      for (int i = 0; i < 3; ++i)
        if (c[i] > 1e6) fail(*e, what + " emission: components must be <= 1e6 (half floats end at 65504)");
      const double peak = std::max(c.x, std::max(c.y, c.z));
      m.emissionLuminance = peak;
      m.emissionColor = peak > 0 ? c / peak : glm::dvec3(1);
    }
    return m;
  }
  auto ior = [&](const char* key, double& out, MaterialParam param) {
    const YamlNode* v = find(n, key);
    if (!v) return;
    if (v->isMap()) return textured(*v, key, param);  // (the map's values: 1 + 2·value, so that [0, 1] covers [1, 3])
    out = number(*v, what + " " + key, 1, 3);
  };
  unit("base_weight", m.baseWeight, MaterialParam::BaseWeight);
  rgb("base_color", m.baseColor, MaterialParam::BaseColor);
  unit("base_metalness", m.baseMetalness, MaterialParam::BaseMetalness);
  unit("base_diffuse_roughness", m.baseDiffuseRoughness, MaterialParam::BaseDiffuseRoughness);
  unit("specular_weight", m.specularWeight, MaterialParam::SpecularWeight);
  rgb("specular_color", m.specularColor, MaterialParam::SpecularColor);
  unit("specular_roughness", m.specularRoughness, MaterialParam::SpecularRoughness);
  ior("specular_ior", m.specularIor, MaterialParam::SpecularIor);
  unit("transmission_weight", m.transmissionWeight, MaterialParam::TransmissionWeight);
  rgb("transmission_color", m.transmissionColor, MaterialParam::TransmissionColor);
  if (const YamlNode* v = find(n, "transmission_depth")) {
    plain(*v, "transmission_depth");
    m.transmissionDepth = number(*v, what + " transmission_depth", 0, 1e9);
  }
  unit("coat_weight", m.coatWeight, MaterialParam::CoatWeight);
  rgb("coat_color", m.coatColor, MaterialParam::CoatColor);
  unit("coat_roughness", m.coatRoughness, MaterialParam::CoatRoughness);
  ior("coat_ior", m.coatIor, MaterialParam::CoatIor);
  surfaceMaps(n, what, m);
  if (const YamlNode* v = find(n, "emission_luminance")) {
    plain(*v, "emission_luminance");
    m.emissionLuminance = number(*v, what + " emission_luminance", 0, 1e6);
  }
  if (const YamlNode* v = find(n, "emission_color")) {
    plain(*v, "emission_color");
    m.emissionColor = color(*v, what + " emission_color");
    for (int i = 0; i < 3; ++i)
      if (m.emissionColor[i] > 1) fail(*v, what + " emission_color: components must be <= 1 (emission_luminance scales it)");
  }
  if (const YamlNode* v = find(n, "geometry_thin_walled")) m.thinWalled = boolean(*v, what + " geometry_thin_walled");
  unit("geometry_opacity", m.geometryOpacity);
  return m;
}

void SceneReader::surfaceMaps(const YamlNode& n, const std::string& what, MaterialDesc& m) const {
  if (const YamlNode* v = find(n, "normal_map")) {
    m.normalMap = texture(*v, what + " normal_map", false, "strength");
    if (const YamlNode* s = find(*v, "strength")) m.normalStrength = number(*s, what + " normal_map strength", 0, 10);
  }
  if (const YamlNode* v = find(n, "bump")) {
    m.bumpMap = texture(*v, what + " bump", false, "height");
    if (const YamlNode* h = find(*v, "height")) m.bumpHeight = number(*h, what + " bump height", -1e6, 1e6);
  }
  if (m.normalMap && m.bumpMap) fail(*find(n, "bump"), what + ": bump and normal_map both perturb the normal: give one");
}

}  // namespace spindle
