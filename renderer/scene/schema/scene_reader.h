#pragma once
// The scene schema: each entity of a scene file read in one place, on the typed-YAML
// layer (typed_yaml.h). One class, its parts in one file each:
//   tracks.cpp (rotation and vector tracks, keys), render_settings.cpp, camera.cpp,
//   lights.cpp, materials.cpp, shapes.cpp, objects.cpp, world.cpp (ground, background),
//   scene_reader.cpp (the top level, and the one-line keys: fps, frames, output, ambient).
#include <functional>
#include <set>
#include <string>
#include <vector>

#include "scene/typed_yaml.h"
#include "spindle/scene/scene.h"
#include "spindle/scene/scene_loader.h"

namespace spindle {

class SceneReader : public YamlReader {
 public:
  SceneReader(std::string file, const LoadLimits& limits) : YamlReader(std::move(file)), limits_(limits) {}

  /// The whole scene from its document's root.
  SceneDesc load(const YamlNode& root);

 private:
  double keyTime(const YamlNode& key, const std::string& what) const;
  RotationKey rotationKey(const YamlNode& n, const std::string& what, bool isKey) const;
  RotationTrack rotationTrack(const YamlNode& n, const std::string& what) const;
  /// A key's value, read from its node (the vector of a vector track, a scalar track's number).
  using KeyValueReader = std::function<glm::dvec3(const YamlNode& value, const std::string& what)>;
  /// `{interpolation: linear|step|catmull-rom, keys: [{frame: F, value: ...}]}`.
  VectorTrack keyedTrack(const YamlNode& n, const std::string& what, const KeyValueReader& value) const;
  VectorTrack vectorTrack(const YamlNode& n, const std::string& what, glm::dvec3 fallback) const;
  /// A number or `{interpolation: linear|step|catmull-rom, keys: [{frame: F, value: V}]}`,
  /// every value in [lo, hi] (lo excluded when loOpen).
  ScalarTrack scalarTrack(const YamlNode& n, const std::string& what, double lo, double hi, bool loOpen = false) const;
  void renderSettings(const YamlNode& n, RenderSettings& r) const;
  CameraDesc camera(const YamlNode& n) const;
  LightDesc light(const YamlNode& n, const std::string& what) const;
  /// (warnings: keys that are read but have no effect, file:line:col first.)
  MaterialDesc material(const std::string& name, const YamlNode& n, std::vector<std::string>& warnings) const;
  /// normal_map and bump, of a material's node `n`.
  void surfaceMaps(const YamlNode& n, const std::string& what, MaterialDesc& m) const;
  /// `{texture: FILE, ...}` (textures.cpp); `color`: of a colour parameter; `extraKey`: one
  /// more key the map may hold (a normal map's strength), read by the caller.
  TextureDesc texture(const YamlNode& n, const std::string& what, bool color, std::string_view extraKey = {}) const;
  EnvironmentDesc environment(const YamlNode& n) const;
  /// A texture's or the environment's frame token: `animated` when `path` (the value of
  /// `file`) has one, `frameOffset` from the map `n`'s frame_offset (refused without one).
  void frameToken(const YamlNode& n, const YamlNode& file, const std::string& path, const std::string& what, bool& animated,
                  int& frameOffset) const;
  ShapeDesc shape(const std::string& name, const YamlNode& n) const;
  ObjectDesc object(const YamlNode& n, const std::string& what, std::set<std::string>& names,
                    const std::vector<std::string>& shapeNames, const std::vector<std::string>& materialNames) const;
  GroundDesc ground(const YamlNode& n, const std::vector<std::string>& materialNames) const;
  BackgroundDesc background(const YamlNode& n) const;

  double fps_ = 24;  // set from the scene's fps before any key is read
  LoadLimits limits_;
};

}  // namespace spindle
