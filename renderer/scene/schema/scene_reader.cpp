// The top level of a scene file: which keys it may have, in which order its parts are
// read (fps before any key; names before what refers to them).
#include "scene/schema/scene_reader.h"

#include "spindle/scene/frame_spec.h"
#include "spindle/scene/scene_assets.h"

namespace spindle {

SceneDesc SceneReader::load(const YamlNode& root) {
  if (root.kind == YamlNode::Kind::Null) fail(root, "the scene file is empty");
  map(root, "scene", {"fps", "frames", "output", "render", "camera", "lights", "materials", "shapes", "objects", "ground", "background", "environment", "ambient"});
  SceneDesc scene;
  scene.file = file_;
  if (const YamlNode* f = find(root, "fps")) scene.fps = fps_ = number(*f, "fps", 0, 1000, true);
  if (const YamlNode* f = find(root, "frames")) {
    if (!f->isScalar()) fail(*f, "frames: expected a frame spec such as 1-48");
    try {
      scene.frames.frames = parseFrameSpec(f->text);
      scene.frames.spec = f->text;
    } catch (const UsageError& e) {
      fail(*f, std::string("frames: ") + e.what());
    }
  } else {
    scene.frames.frames = {1};
    scene.frames.spec = "1";
  }
  scene.outputLoc = SourceLoc{file_, 0, 0};
  if (const YamlNode* o = find(root, "output")) scene.output = string(*o, "output"), scene.outputLoc = loc(*o);
  if (const YamlNode* r = find(root, "render")) renderSettings(*r, scene.render);
  if (scene.render.color.any()) scene.render.color.configPath = resolveAssetPath(scene, scene.render.color.config);
  scene.camera = camera(required(root, "camera", "scene"));

  if (const YamlNode* lights = find(root, "lights")) {
    if (!lights->isSequence()) fail(*lights, "lights: expected a list of lights");
    for (size_t i = 0; i < lights->items.size(); ++i)
      scene.lights.push_back(light(*lights->items[i], "light " + std::to_string(i + 1)));
  }
  std::vector<std::string> materialNames, shapeNames;
  if (const YamlNode* ms = find(root, "materials")) {
    if (!ms->isMap()) fail(*ms, "materials: expected a map of name: {color: ...}");
    for (size_t i = 0; i < ms->keys.size(); ++i) {
      scene.materials.push_back(material(ms->keys[i]->text, *ms->items[i], scene.warnings));
      materialNames.push_back(ms->keys[i]->text);
    }
  }
  if (const YamlNode* ss = find(root, "shapes")) {
    if (!ss->isMap()) fail(*ss, "shapes: expected a map of name: {profile: ...}");
    for (size_t i = 0; i < ss->keys.size(); ++i) {
      scene.shapes.push_back(shape(ss->keys[i]->text, *ss->items[i]));
      shapeNames.push_back(ss->keys[i]->text);
    }
  }
  if (const YamlNode* g = find(root, "ground")) scene.ground = ground(*g, materialNames);
  if (const YamlNode* b = find(root, "background")) scene.background = background(*b);
  if (const YamlNode* e = find(root, "environment")) {
    if (const YamlNode* b = find(root, "background"))
      fail(*e, "environment: the scene has a background too (line " + std::to_string(b->line) + "): give one or the other");
    scene.environment = environment(*e);
  }
  if (const YamlNode* a = find(root, "ambient")) {
    scene.ambient = color(*a, "ambient");
    if (scene.render.integrator == Integrator::Path && scene.ambient != glm::dvec3(0))
      scene.warnings.push_back(loc(*a).str() + ": ambient is ignored under render integrator: path (light bounces between surfaces instead)");
  }
  if (const YamlNode* objects = find(root, "objects")) {
    if (!objects->isSequence()) fail(*objects, "objects: expected a list of objects");
    std::set<std::string> names;
    for (size_t i = 0; i < objects->items.size(); ++i) {
      scene.objects.push_back(object(*objects->items[i], "object " + std::to_string(i + 1), names, shapeNames, materialNames));
    }
  }
  return scene;
}

}  // namespace spindle
