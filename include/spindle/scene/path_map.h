#pragma once
/// Path mapping between platforms, in Open Job Description's `pathmapping-1.0` format
/// (the file Deadline Cloud and other OpenJD runners hand a task):
///
///   {"version": "pathmapping-1.0",
///    "path_mapping_rules": [{"source_path_format": "WINDOWS", "source_path": "Z:\\shots",
///                            "destination_path": "/mnt/shots"}]}
///
/// A rule matches a path that lies in its source_path, compared component by component
/// (WINDOWS: either slash, letters in any case; POSIX: exactly); the rule with the most
/// components in its source_path wins (the first of them in the file on a tie). The
/// path's components past the source are joined to destination_path with '/'.
#include <string>
#include <vector>

#include "spindle/scene/scene.h"

namespace spindle {

class PathMap {
 public:
  struct Rule {
    bool windows = false;  ///< source_path_format WINDOWS (else POSIX)
    std::string source, destination;
  };

  PathMap() = default;
  explicit PathMap(std::vector<Rule> rules);

  /// Reads a pathmapping-1.0 file. Throws InputError (missing, unreadable) or SceneError
  /// (file:line:col of what is wrong in it).
  static PathMap fromFile(const std::string& path);

  /// `path` through the best matching rule, or as it is when none matches.
  std::string map(const std::string& path) const;

  /// Every path the scene holds, through map(): its output pattern (and any file it will
  /// name later: textures, assets).
  void mapScenePaths(SceneDesc& scene) const;
  bool empty() const { return rules_.empty(); }

 private:
  std::vector<Rule> rules_;  // most source components first
};

}  // namespace spindle
