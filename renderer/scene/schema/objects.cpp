// objects: a shape with a material, placed by rotation, translation and scale tracks
// about a pivot.
#include "scene/schema/scene_reader.h"

namespace spindle {

ObjectDesc SceneReader::object(const YamlNode& on, const std::string& what, std::set<std::string>& names,
                               const std::vector<std::string>& shapeNames, const std::vector<std::string>& materialNames) const {
  map(on, what, {"name", "shape", "material", "rotation", "translation", "scale", "pivot"});
  ObjectDesc o;
  o.loc = loc(on);
  o.name = string(required(on, "name", what), what + " name");
  if (!names.insert(o.name).second) fail(*find(on, "name"), what + ": duplicate object name '" + o.name + "'");
  const std::string owhat = "object '" + o.name + "'";
  o.shape = lookup(required(on, "shape", owhat), owhat + " shape", shapeNames);
  if (const YamlNode* m = find(on, "material")) o.material = lookup(*m, owhat + " material", materialNames);
  if (const YamlNode* r = find(on, "rotation")) o.rotation = rotationTrack(*r, owhat + " rotation");
  if (const YamlNode* p = find(on, "pivot")) o.pivot = vec<3>(*p, owhat + " pivot");
  if (const YamlNode* t = find(on, "translation")) o.translation = vectorTrack(*t, owhat + " translation", {0, 0, 0});
  o.scale.fallback = {1, 1, 1};
  // Any scale, zero (the object vanishes) and negative (a mirror image) included.
  if (const YamlNode* s = find(on, "scale")) o.scale = vectorTrack(*s, owhat + " scale", {1, 1, 1});
  return o;
}

}  // namespace spindle
