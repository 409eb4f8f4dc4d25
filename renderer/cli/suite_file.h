#pragma once
// A regression suite's file (`spindle suite SUITE.yaml`): the tests, each a scene with
// the frames and overrides to render and the thresholds to compare its frames with
// their references by. Read with the scene's YAML layer: every error at file:line:col.
#include <optional>
#include <string>
#include <vector>

#include "cli/diff_thresholds.h"

namespace spindle::cli {

struct SuiteTest {
  std::string name;        ///< `name`, else the scene file's stem: names its frames and references
  std::string scene;       ///< resolved against the suite file's folder
  std::string frames;      ///< a --frames spec
  std::string resolution;  ///< "WxH"; empty: the scene's
  std::optional<int> samples;
  std::string integrator;  ///< empty: the scene's
  std::string reference;   ///< the references' pattern, resolved
  /// The test's `thresholds`, else the suite's; none anywhere: diff's defaults.
  std::optional<Thresholds> thresholds;
  int line = 0, col = 0;   ///< where the test starts in the suite file
};

struct SuiteFile {
  std::string path;
  std::string references;  ///< the folder (resolved)
  std::string output;      ///< where the renders go (resolved)
  std::vector<SuiteTest> tests;
};

/// Reads SUITE.yaml; throws SceneError (file:line:col) or InputError (unreadable).
/// `outputOverride` (--output) replaces the file's `output`.
SuiteFile readSuiteFile(const std::string& path, const std::string& outputOverride = "");

}  // namespace spindle::cli
