#include "spindle/scene/path_map.h"

#include <algorithm>
#include <cctype>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "spindle/error.h"
#include "spindle/scene/scene_assets.h"
#include "scene/typed_yaml.h"
#include "scene/yaml_document.h"

namespace spindle {

namespace {

/// A path's components: the first is the root ("/", "Z:\", "\\server\share\") when it
/// has one; empty components and "." are dropped, ".." is kept (as OpenJD keeps it).
struct Parts {
  std::vector<std::string> parts;
  bool trailingSlash = false;
};

Parts split(const std::string& path, bool windows) {
  Parts out;
  auto isSep = [&](char c) { return c == '/' || (windows && c == '\\'); };
  size_t i = 0;
  if (windows) {
    if (path.size() >= 2 && std::isalpha(static_cast<unsigned char>(path[0])) && path[1] == ':') {
      std::string root = path.substr(0, 2);
      i = 2;
      if (i < path.size() && isSep(path[i])) root += '\\', ++i;
      out.parts.push_back(root);
    } else if (path.size() >= 2 && isSep(path[0]) && isSep(path[1])) {  // \\server\share
      size_t j = 2, k = 0;
      std::string root = "\\\\";
      for (; j < path.size() && k < 2; ++j) {
        if (isSep(path[j])) {
          root += '\\';
          ++k;
          continue;
        }
        root += path[j];
      }
      if (k < 2) root += '\\';
      out.parts.push_back(root);
      i = j;
    } else if (!path.empty() && isSep(path[0])) {
      out.parts.push_back("\\");
      i = 1;
    }
  } else if (!path.empty() && path[0] == '/') {
    out.parts.push_back("/");
    i = 1;
  }
  std::string part;
  for (; i <= path.size(); ++i) {
    if (i == path.size() || isSep(path[i])) {
      if (!part.empty() && part != ".") out.parts.push_back(part);
      part.clear();
    } else {
      part += path[i];
    }
  }
  out.trailingSlash = !path.empty() && isSep(path.back()) && out.parts.size() > 1;
  return out;
}

bool sameComponent(const std::string& a, const std::string& b, bool windows) {
  if (!windows) return a == b;
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    const char x = a[i] == '/' ? '\\' : a[i], y = b[i] == '/' ? '\\' : b[i];
    if (std::tolower(static_cast<unsigned char>(x)) != std::tolower(static_cast<unsigned char>(y))) return false;
  }
  return true;
}

std::string join(const std::vector<std::string>& parts) {
  std::string out;
  for (const std::string& p : parts) {
    if (out.empty()) out = p;
    else out += (out.back() == '/' ? "" : "/") + p;
  }
  return out;
}

}  // namespace

PathMap::PathMap(std::vector<Rule> rules) : rules_(std::move(rules)) {
  std::stable_sort(rules_.begin(), rules_.end(), [](const Rule& a, const Rule& b) {
    return split(a.source, a.windows).parts.size() > split(b.source, b.windows).parts.size();
  });
}

std::string PathMap::map(const std::string& path) const {
  for (const Rule& rule : rules_) {
    const Parts source = split(rule.source, rule.windows), in = split(path, rule.windows);
    if (source.parts.empty() || in.parts.size() < source.parts.size()) continue;
    bool match = true;
    for (size_t i = 0; i < source.parts.size() && match; ++i) match = sameComponent(source.parts[i], in.parts[i], rule.windows);
    if (!match) continue;
    std::vector<std::string> out = split(rule.destination, false).parts;
    out.insert(out.end(), in.parts.begin() + static_cast<long>(source.parts.size()), in.parts.end());
    return join(out) + (in.trailingSlash ? "/" : "");
  }
  return path;
}

void PathMap::mapScenePaths(SceneDesc& scene) const {
  scene.output = map(scene.output);
  for (MaterialDesc& m : scene.materials) {
    for (MaterialTexture& t : m.textures) t.texture.path = map(t.texture.path);
    if (m.normalMap) m.normalMap->path = map(m.normalMap->path);
    if (m.bumpMap) m.bumpMap->path = map(m.bumpMap->path);
  }
  if (scene.environment.enabled) scene.environment.path = map(scene.environment.path);
  if (scene.render.color.any()) {
    scene.render.color.config = map(scene.render.color.config);
    scene.render.color.configPath = resolveAssetPath(scene, scene.render.color.config);
  }
}

PathMap PathMap::fromFile(const std::string& file) {
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec)) throw InputError("cannot read path mapping rules '" + file + "': it is a directory");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError("cannot read path mapping rules '" + file + "': " + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  // JSON is YAML: the scene parser reads it, positions and limits included, and the
  // scene's typed reader checks it (known keys with "did you mean", names, choices).
  const auto root = parseYaml(text.str(), file);
  const YamlReader yaml(file);
  if (!root->isMap()) yaml.fail(*root, "path mapping: expected an object with version and path_mapping_rules");
  yaml.map(*root, "path mapping", {"version", "path_mapping_rules"});
  const YamlNode* version = YamlReader::find(*root, "version");
  if (!version || version->text != "pathmapping-1.0")
    yaml.fail(version ? *version : *root, "path mapping: version must be \"pathmapping-1.0\"");
  const YamlNode* list = YamlReader::find(*root, "path_mapping_rules");
  if (!list || !list->isSequence()) yaml.fail(list ? *list : *root, "path mapping: path_mapping_rules must be a list");
  std::vector<Rule> rules;
  for (const auto& item : list->items) {
    if (!item->isMap()) yaml.fail(*item, "path mapping rule: expected an object");
    yaml.map(*item, "path mapping rule", {"source_path_format", "source_path", "destination_path"});
    const YamlNode* format = YamlReader::find(*item, "source_path_format");
    const YamlNode* source = YamlReader::find(*item, "source_path");
    const YamlNode* dest = YamlReader::find(*item, "destination_path");
    if (!format || !source || !dest) yaml.fail(*item, "path mapping rule: needs source_path_format, source_path and destination_path");
    std::string f = format->text;
    std::transform(f.begin(), f.end(), f.begin(), [](unsigned char c) { return std::toupper(c); });
    if (!format->isScalar() || (f != "WINDOWS" && f != "POSIX"))
      yaml.fail(*format, "path mapping rule: source_path_format must be WINDOWS or POSIX");
    Rule rule;
    rule.windows = f == "WINDOWS";
    if (!source->isScalar() || source->text.empty()) yaml.fail(*source, "path mapping rule: source_path must be a non-empty string");
    if (!dest->isScalar() || dest->text.empty() || dest->text[0] != '/')
      yaml.fail(*dest, "path mapping rule: destination_path must be an absolute POSIX path (this is Linux)");
    rule.source = source->text;
    rule.destination = dest->text;
    rules.push_back(std::move(rule));
  }
  return PathMap(std::move(rules));
}

}  // namespace spindle
