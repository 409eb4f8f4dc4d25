#include "cli/suite_file.h"

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "scene/typed_yaml.h"
#include "spindle/error.h"
#include "spindle/scene/frame_spec.h"
#include "spindle/sequence/output_path.h"

namespace spindle::cli {

namespace fs = std::filesystem;

namespace {

class SuiteReader : public YamlReader {
 public:
  SuiteReader(std::string file, fs::path folder) : YamlReader(std::move(file)), folder_(std::move(folder)) {}

  /// A path relative to the suite file's folder.
  std::string path(const YamlNode& n, const std::string& what) const {
    const std::string p = string(n, what);
    return fs::path(p).is_absolute() ? p : (folder_ / p).lexically_normal().string();
  }

  Thresholds thresholds(const YamlNode& n, const std::string& what) const {
    map(n, what, thresholdKeys());
    Thresholds t;
    for (size_t i = 0; i < n.keys.size(); ++i) {
      const std::string& key = n.keys[i]->text;
      const YamlNode& v = *n.items[i];
      const std::string at = what + "." + key;
      auto num = [&] { return number(v, at); };
      if (key == "fail") t.fail = num();
      else if (key == "failrelative") t.failRelative = num();
      else if (key == "failpercent") t.failPercent = num();
      else if (key == "hardfail") t.hardFail = num();
      else if (key == "warn") t.warn = num();
      else if (key == "warnrelative") t.warnRelative = num();
      else if (key == "warnpercent") t.warnPercent = num();
      else if (key == "hardwarn") t.hardWarn = num();
      else if (key == "allowfailures") t.allowFailures = integer(v, at, 0, 1LL << 40);
      else if (key == "fail_mean") t.failMean = num();
      else if (key == "warn_mean") t.warnMean = num();
      else if (key == "fail_rms") t.failRms = num();
      else if (key == "warn_rms") t.warnRms = num();
      else if (key == "min_psnr") t.minPsnr = num();
      else if (key == "warn_psnr") t.warnPsnr = num();
      else if (key == "downsample") t.downsample = static_cast<int>(integer(v, at, 1, 4096));
      else if (key == "blur") t.blur = num();
      else if (key == "ztest") t.ztest = number(v, at, 0, 1, true);
      else if (key == "perceptual") t.perceptual = boolean(v, at);
      else if (key == "same_format") t.sameFormat = boolean(v, at);
      else if (key == "nan_match") {
        if (v.isSequence()) {
          for (const auto& c : v.items) t.nanMatchChannels.push_back(string(*c, at));
          if (t.nanMatchChannels.empty()) fail(v, at + ": name at least one channel (or write true or false)");
        } else {
          t.nanMatchAll = boolean(v, at);
        }
      }
    }
    // A map of modifiers alone (downsample, nan_match...) turns every criterion off: every
    // frame would pass, which is never what was meant.
    bool criterion = false;
    for (const auto& key : n.keys) criterion |= isCriterion(key->text);
    if (!criterion)
      fail(n, what + ": names no criterion (fail, failpercent, hardfail, warn..., fail_mean, fail_rms, min_psnr, ztest...): every frame "
                     "would pass; leave `thresholds` out for diff's defaults");
    try {
      (void)diffOptions(t, true, what + ".");  // ranges and combinations, at the map
    } catch (const UsageError& e) {
      fail(n, e.what());
    }
    return t;
  }

 private:
  fs::path folder_;
};

std::string stemOf(const std::string& p) { return fs::path(p).stem().string(); }

}  // namespace

SuiteFile readSuiteFile(const std::string& path, const std::string& outputOverride) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot read the suite file '" + path + "': " + (fs::exists(path) ? "permission denied" : "no such file"));
  std::ostringstream text;
  text << in.rdbuf();
  const auto root = parseYaml(text.str(), path);
  const fs::path folder = fs::path(path).parent_path().empty() ? fs::path(".") : fs::path(path).parent_path();
  SuiteReader r(path, folder);
  if (root->kind == YamlNode::Kind::Null) throw SceneError({path, 1, 1}, "the suite is empty: it needs `tests:`, a list of {scene, frames}");
  r.map(*root, "the suite", {"tests", "references", "output", "thresholds", "resolution", "samples", "integrator"});
  SuiteFile suite;
  suite.path = path;
  const YamlNode* refs = YamlReader::find(*root, "references");
  suite.references = refs ? r.path(*refs, "references") : (folder / "references").lexically_normal().string();
  const YamlNode* out = YamlReader::find(*root, "output");
  suite.output = !outputOverride.empty() ? outputOverride
                 : out                   ? r.path(*out, "output")
                                         : (folder / (stemOf(path) + "_output")).lexically_normal().string();
  std::optional<Thresholds> suiteThresholds;
  if (const YamlNode* t = YamlReader::find(*root, "thresholds")) suiteThresholds = r.thresholds(*t, "thresholds");
  // Suite-wide render overrides, each test's own replacing them.
  auto resolutionOf = [&](const YamlNode& n, const std::string& what) {
    const glm::dvec2 v = r.vec<2>(n, what);
    for (int i = 0; i < 2; ++i)
      if (v[i] != std::floor(v[i]) || v[i] < 1 || v[i] > 16384) r.fail(n, what + ": width and height are whole numbers in [1, 16384]");
    return std::to_string(static_cast<int>(v[0])) + "x" + std::to_string(static_cast<int>(v[1]));
  };
  auto integratorOf = [&](const YamlNode& n, const std::string& what) {
    return std::string(r.choice<const char*>(n, what, {{"direct", "direct"}, {"path", "path"}}));
  };
  std::string resolution, integrator;
  std::optional<int> samples;
  if (const YamlNode* n = YamlReader::find(*root, "resolution")) resolution = resolutionOf(*n, "resolution");
  if (const YamlNode* n = YamlReader::find(*root, "samples")) samples = static_cast<int>(r.integer(*n, "samples", 1, 65536));
  if (const YamlNode* n = YamlReader::find(*root, "integrator")) integrator = integratorOf(*n, "integrator");

  const YamlNode& tests = r.required(*root, "tests", "the suite");
  if (!tests.isSequence() || tests.items.empty())
    r.fail(tests, "tests: expected a list of {scene, frames}, got " + (tests.isSequence() ? std::string("an empty list") : YamlReader::kindName(tests)));
  std::set<std::string> names;
  for (size_t i = 0; i < tests.items.size(); ++i) {
    const YamlNode& n = *tests.items[i];
    const std::string what = "tests[" + std::to_string(i) + "]";
    r.map(n, what, {"scene", "frames", "name", "resolution", "samples", "integrator", "thresholds", "reference"});
    SuiteTest t;
    t.line = n.line, t.col = n.col;
    t.scene = r.path(r.required(n, "scene", what), what + ".scene");
    const YamlNode& frames = r.required(n, "frames", what);
    if (!frames.isScalar()) r.fail(frames, what + ".frames: expected a frame spec such as 1-48 or 1,24,48, got " + YamlReader::kindName(frames));
    t.frames = frames.text;
    try {
      (void)parseFrameSpec(t.frames);
    } catch (const std::exception& e) {
      r.fail(frames, what + ".frames: " + e.what());
    }
    const YamlNode* name = YamlReader::find(n, "name");
    t.name = name ? r.string(*name, what + ".name") : stemOf(t.scene);
    if (t.name.find('/') != std::string::npos || t.name == "." || t.name == "..")
      r.fail(name ? *name : n, what + ".name: '" + t.name + "' names files: no '/' in it");
    if (!names.insert(t.name).second)
      r.fail(name ? *name : n, what + ": a second test named '" + t.name + "' (its frames and references would be the first's): give it a `name`");
    const YamlNode* res = YamlReader::find(n, "resolution");
    t.resolution = res ? resolutionOf(*res, what + ".resolution") : resolution;
    const YamlNode* spp = YamlReader::find(n, "samples");
    t.samples = spp ? std::optional<int>(static_cast<int>(r.integer(*spp, what + ".samples", 1, 65536))) : samples;
    const YamlNode* integ = YamlReader::find(n, "integrator");
    t.integrator = integ ? integratorOf(*integ, what + ".integrator") : integrator;
    const YamlNode* th = YamlReader::find(n, "thresholds");
    t.thresholds = th ? std::optional<Thresholds>(r.thresholds(*th, what + ".thresholds")) : suiteThresholds;
    const YamlNode* ref = YamlReader::find(n, "reference");
    t.reference = ref ? r.path(*ref, what + ".reference") : (fs::path(suite.references) / (t.name + "_####.exr")).string();
    if (ref) {
      if (!hasFramePlaceholder(t.reference)) r.fail(*ref, what + ".reference: the pattern needs a frame token ('#' run or %04d), e.g. refs/" + t.name + "_####.exr");
      if (const std::string problem = framePatternProblem(t.reference); !problem.empty()) r.fail(*ref, what + ".reference: " + problem);
    }
    suite.tests.push_back(std::move(t));
  }
  return suite;
}

}  // namespace spindle::cli
