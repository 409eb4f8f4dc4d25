// materials: OpenPBR Surface's parameters (scenes/README.md, "Materials"), or the keys of
// Spindle's first materials, read onto them by the rule documented there. A material
// uses one set or the other.
#include <algorithm>

#include "scene/schema/scene_reader.h"

namespace spindle {

namespace {

constexpr std::string_view kOldKeys[] = {"color", "specular", "roughness", "reflectivity", "emission"};

}  // namespace

MaterialDesc SceneReader::material(const std::string& name, const YamlNode& n) const {
  const std::string what = "material '" + name + "'";
  map(n, what, {"base_weight", "base_color", "base_metalness", "base_diffuse_roughness", "specular_weight", "specular_color",
                "specular_roughness", "specular_ior", "transmission_weight", "transmission_color", "transmission_depth",
                "coat_weight", "coat_color", "coat_roughness", "coat_ior", "emission_luminance", "emission_color",
                "geometry_thin_walled", "geometry_opacity", "color", "specular", "roughness", "reflectivity", "emission"});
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
                      std::to_string(newKey->line) + ") an OpenPBR one: use one set (scenes/README.md, \"Materials\", maps the first onto the second)");
  auto unit = [&](const char* key, double& out) {
    if (const YamlNode* v = find(n, key)) out = number(*v, what + " " + key, 0, 1);
  };
  auto rgb = [&](const char* key, glm::dvec3& out) {
    if (const YamlNode* v = find(n, key)) {
      out = color(*v, what + " " + key);
      for (int i = 0; i < 3; ++i)
        if (out[i] > 1) fail(*v, what + " " + key + ": components must be <= 1 (a share of the light: energy conservation)");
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
    rgb("color", m.baseColor);
    unit("specular", m.specularWeight);
    unit("roughness", m.specularRoughness);
    unit("reflectivity", m.baseMetalness);
    if (m.baseMetalness > 0) m.specularWeight = 1, m.specularRoughness = 0;
    if (const YamlNode* e = find(n, "emission")) {
      const glm::dvec3 c = color(*e, what + " emission");
      for (int i = 0; i < 3; ++i)
        if (c[i] > 1e6) fail(*e, what + " emission: components must be <= 1e6 (half floats end at 65504)");
      const double peak = std::max(c.x, std::max(c.y, c.z));
      m.emissionLuminance = peak;
      m.emissionColor = peak > 0 ? c / peak : glm::dvec3(1);
    }
    return m;
  }
  unit("base_weight", m.baseWeight);
  rgb("base_color", m.baseColor);
  unit("base_metalness", m.baseMetalness);
  unit("base_diffuse_roughness", m.baseDiffuseRoughness);
  unit("specular_weight", m.specularWeight);
  rgb("specular_color", m.specularColor);
  unit("specular_roughness", m.specularRoughness);
  if (const YamlNode* v = find(n, "specular_ior")) m.specularIor = number(*v, what + " specular_ior", 1, 3);
  unit("transmission_weight", m.transmissionWeight);
  rgb("transmission_color", m.transmissionColor);
  if (const YamlNode* v = find(n, "transmission_depth")) m.transmissionDepth = number(*v, what + " transmission_depth", 0, 1e9);
  unit("coat_weight", m.coatWeight);
  rgb("coat_color", m.coatColor);
  unit("coat_roughness", m.coatRoughness);
  if (const YamlNode* v = find(n, "coat_ior")) m.coatIor = number(*v, what + " coat_ior", 1, 3);
  if (const YamlNode* v = find(n, "emission_luminance")) m.emissionLuminance = number(*v, what + " emission_luminance", 0, 1e6);
  if (const YamlNode* v = find(n, "emission_color")) {
    m.emissionColor = color(*v, what + " emission_color");
    for (int i = 0; i < 3; ++i)
      if (m.emissionColor[i] > 1) fail(*v, what + " emission_color: components must be <= 1 (emission_luminance scales it)");
  }
  if (const YamlNode* v = find(n, "geometry_thin_walled")) m.thinWalled = boolean(*v, what + " geometry_thin_walled");
  unit("geometry_opacity", m.geometryOpacity);
  return m;
}

}  // namespace spindle
