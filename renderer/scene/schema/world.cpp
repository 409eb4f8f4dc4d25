// The world around the objects: the ground plane and the sky.
#include "scene/schema/scene_reader.h"

namespace spindle {

GroundDesc SceneReader::ground(const YamlNode& n, const std::vector<std::string>& materialNames) const {
  GroundDesc ground;
  map(n, "ground", {"height", "material", "checker"});
  ground.enabled = true;
  if (const YamlNode* h = find(n, "height")) ground.height = number(*h, "ground height");
  ground.material = lookup(required(n, "material", "ground"), "ground material", materialNames);
  if (const YamlNode* c = find(n, "checker")) {
    map(*c, "ground checker", {"size", "material"});
    ground.checkerMaterial = lookup(required(*c, "material", "ground checker"), "ground checker material", materialNames);
    if (const YamlNode* s = find(*c, "size")) ground.checkerSize = number(*s, "ground checker size", 0, 1e6, true);
  }
  return ground;
}

BackgroundDesc SceneReader::background(const YamlNode& n) const {
  BackgroundDesc bg;
  if (n.isSequence()) {
    bg.top = bg.bottom = color(n, "background");
  } else {
    map(n, "background", {"top", "bottom"});
    bg.top = color(required(n, "top", "background"), "background top");
    bg.bottom = color(required(n, "bottom", "background"), "background bottom");
  }
  return bg;
}

}  // namespace spindle
