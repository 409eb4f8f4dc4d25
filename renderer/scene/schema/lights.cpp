// lights: point, directional and area (rectangle, sphere) lights.
#include "scene/schema/scene_reader.h"
#include "spindle/scene/rotation.h"

namespace spindle {

LightDesc SceneReader::light(const YamlNode& n, const std::string& what) const {
  if (!n.isMap()) fail(n, what + ": expected a map");
  LightDesc l;
  l.loc = loc(n);
  l.type = choice<LightType>(required(n, "type", what), what + " type",
                             {{"point", LightType::Point}, {"directional", LightType::Directional}, {"area", LightType::Area}});
  switch (l.type) {
    case LightType::Point: map(n, what + " (point)", {"type", "position", "intensity", "color"}); break;
    case LightType::Directional: map(n, what + " (directional)", {"type", "direction", "intensity", "color"}); break;
    case LightType::Area:
      map(n, what + " (area)", {"type", "shape", "position", "normal", "size", "radius", "intensity", "color", "samples"});
      break;
  }
  if (l.type != LightType::Directional) l.position = vec<3>(required(n, "position", what), what + " position");
  if (l.type == LightType::Directional) l.direction = unitVector(nonZero(required(n, "direction", what), what + " direction"));
  if (const YamlNode* i = find(n, "intensity")) l.intensity = number(*i, what + " intensity", 0, 1e12);
  if (const YamlNode* c = find(n, "color")) l.color = color(*c, what + " color");
  if (l.type == LightType::Area) {
    if (const YamlNode* s = find(n, "shape"))
      l.shape = choice<AreaShape>(*s, what + " shape", {{"rectangle", AreaShape::Rectangle}, {"sphere", AreaShape::Sphere}});
    if (l.shape == AreaShape::Rectangle) {
      if (find(n, "radius")) fail(*find(n, "radius"), what + ": 'radius' is for sphere area lights; rectangles take 'size'");
      if (const YamlNode* s = find(n, "size")) {
        l.size = vec<2>(*s, what + " size");
        if (l.size.x <= 0 || l.size.y <= 0) fail(*s, what + " size: must be positive");
      }
      if (const YamlNode* d = find(n, "normal")) l.direction = unitVector(nonZero(*d, what + " normal"));
    } else {
      if (find(n, "size")) fail(*find(n, "size"), what + ": 'size' is for rectangle area lights; spheres take 'radius'");
      if (find(n, "normal")) fail(*find(n, "normal"), what + ": 'normal' is for rectangle area lights");
      if (const YamlNode* r = find(n, "radius")) l.radius = number(*r, what + " radius", 0, 1e6, true);
    }
    if (const YamlNode* s = find(n, "samples")) l.samples = static_cast<int>(integer(*s, what + " samples", 1, 1024));
  }
  return l;
}

}  // namespace spindle
