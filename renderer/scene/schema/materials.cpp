// materials: colour, the glossy lobe, reflectivity and emission.
#include "scene/schema/scene_reader.h"

namespace spindle {

MaterialDesc SceneReader::material(const std::string& name, const YamlNode& n) const {
  const std::string what = "material '" + name + "'";
  map(n, what, {"color", "specular", "roughness", "reflectivity", "emission"});
  MaterialDesc m;
  m.name = name;
  m.loc = loc(n);
  if (const YamlNode* c = find(n, "color")) m.color = color(*c, what + " color");
  if (const YamlNode* s = find(n, "specular")) m.specular = number(*s, what + " specular", 0, 1);
  if (const YamlNode* r = find(n, "roughness")) m.roughness = number(*r, what + " roughness", 0, 1);
  if (const YamlNode* r = find(n, "reflectivity")) m.reflectivity = number(*r, what + " reflectivity", 0, 1);
  if (const YamlNode* e = find(n, "emission")) {
    m.emission = color(*e, what + " emission");
    for (int i = 0; i < 3; ++i)
      if (m.emission[i] > 1e6) fail(*e, what + " emission: components must be <= 1e6 (half floats end at 65504)");
  }
  for (int i = 0; i < 3; ++i)
    if (m.color[i] > 1) fail(*find(n, "color"), what + " color: albedo components must be <= 1 (energy conservation)");
  return m;
}

}  // namespace spindle
