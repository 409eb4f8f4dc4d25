// Scene file → SceneDesc: the file read, its YAML parsed (yaml_document), the schema
// applied (schema/scene_reader.h, on typed_yaml.h). Every
// value is checked where it is read, and every error names the file, line and column of
// the offending node.
#include "spindle/scene/scene_loader.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "scene/schema/scene_reader.h"
#include "scene/yaml_document.h"

namespace spindle {

namespace {

std::uint64_t fnv1a(const std::string& bytes) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : bytes) h = (h ^ c) * 1099511628211ull;
  return h;
}

std::string readFile(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError("cannot read scene file '" + path + "': it is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot open scene file '" + path + "': " + std::strerror(errno));
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError("cannot read scene file '" + path + "'");
  return ss.str();
}

}  // namespace

SceneDesc loadSceneFromString(const std::string& text, const std::string& name, const LoadLimits& limits) {
  const auto root = parseYaml(text, name);
  SceneDesc scene = SceneReader(name, limits).load(*root);
  scene.contentHash = fnv1a(text);
  return scene;
}

SceneDesc loadSceneFile(const std::string& path, const LoadLimits& limits) {
  return loadSceneFromString(readFile(path), path, limits);
}

}  // namespace spindle
