#pragma once
// The subcommands of `spindle`; main.cpp only parses arguments and dispatches.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "cli/diff_thresholds.h"
#include "spindle/preview/preview.h"
#include "spindle/scene/scene.h"
#include "spindle/scene/scene_loader.h"
#include "spindle/sequence/sequence.h"

namespace spindle::cli {

struct TransformsArgs {
  std::string scene;
  std::string pathMap;  // --path-map: OpenJD pathmapping-1.0 rules
  std::optional<std::string> frames;  // not given: the scene's range
  std::uint64_t maxTriangles = kDefaultMaxTriangles;  // --max-triangles: a shape's mesh budget
};

struct ExportMeshArgs {
  std::string scene, pathMap, output;
  std::optional<double> frame;  // not given: the scene's first frame
  double groundSize = 200;      // the ground's square, edge length
  std::uint64_t maxTriangles = kDefaultMaxTriangles;
};
int runExportMesh(const ExportMeshArgs& args);

struct RenderArgs {
  std::string scene;
  std::string pathMap;         // --path-map: OpenJD pathmapping-1.0 rules for the scene, output and the scene's paths
  std::optional<std::string> frames;  // --frames or -f; not given: the scene's range (or -s/-e/-j)
  std::optional<int> start, end, step;  // Blender-style -s/-e/-j
  std::string output;          // --output; empty = the scene's
  std::string formats;         // --format exr,png; empty = the output's extension
  int threads = 0;
  std::optional<int> samples;  // not given: the scene's
  std::string resolution;      // WxH; empty = the scene's
  /// --skip-existing: "ok" (a frame that is this frame, whole, is done) or "any" (any
  /// file there is); empty: not given.
  std::string skipExisting;
  bool noOverwrite = false, dryRun = false, realDate = false;
  std::string progress = "auto";
  std::string progressFile;    // --progress-file: the progress stream goes there (appended); empty = stdout
  std::optional<int> chunkSize, taskIndex;
  std::optional<int> indexBase;  ///< 1 unless given; only with --chunk-size and --task-index
  std::string statsFile;
  std::string embreeConfig;    // empty = RenderOptions' pinned default
  std::string shadingIsa = "auto";
  int tileSize = 16;
  std::string preview;         // --preview OUT: a contact sheet, GIF or movie of the run's frames; empty = none
  std::uint64_t maxTriangles = kDefaultMaxTriangles;
  std::string integrator;      // --integrator direct|path; empty = the scene's
  /// A suite's test with a z-test: the variance pass, and the colour as 32-bit float (half
  /// storage underflows the variance of a smooth sky).
  bool variancePass = false;
};

int runRender(const RenderArgs& args);
/// What a farm manager reading `--progress json` or `openjd` needs when a render cannot
/// start (bad arguments, an invalid scene): an error and an end event, or openjd_fail,
/// on stdout or appended to `progressFile`.
void reportFailedStart(const std::string& progress, const std::string& message, int exitCode, const std::string& progressFile = "");

/// What render and check share: the scene with the command line's overrides (checked as
/// the scene's own values are), the frames, the plan and the warnings to print.
struct PreparedRun {
  SceneDesc scene;
  std::vector<int> frames;  ///< the whole run's (before any chunk)
  SequenceRequest request;
  SequencePlan plan;
  std::vector<std::string> warnings;
};
PreparedRun prepareRun(const RenderArgs& args);
/// render's check before any frame of the animated textures' files of the frames it
/// renders or verifies (checkAnimatedAssets): SceneError, exit 2. Not check's: there a
/// frame whose file is gone is a frame that cannot be told ok.
void checkRunAssets(const PreparedRun& run);

struct CheckArgs {
  RenderArgs render;         ///< the options that change a frame, as render takes them
  bool json = false;
  std::string statsDir;      ///< --stats-dir: the tasks' --stats files, for seconds, task and attempt
  std::string taskStates;    ///< --task-states: "TASK STATE [EXIT]" lines from the scheduler
};
int runCheck(const CheckArgs& args);
/// check --json's document for a check that could not be made: no frames, the error and
/// its exit code.
void printCheckError(const std::string& message, int exitCode);

struct DiffArgs {
  std::string a, b;        // files, or patterns with a frame token (--frames, or the frames on disk)
  std::optional<std::string> frames;  // compare these frames of two sequences
  std::optional<std::string> channels;  // comma list; none = all
  bool json = false;
  Thresholds thresholds;   // every criterion as given (diff_thresholds.h)
  std::string nanMatch;    // --nan-match: "*" (all channels), a channel list; empty = not given
  std::string diffImage;   // with # for sequences
  double scale = 1;
  std::string report;      // folder for the HTML report; empty = none
  std::string junit;       // --junit FILE: JUnit XML; empty = none
  std::string annotations; // --annotations github; empty = none
};

int runDiff(const DiffArgs& args);
/// Runs a comparing command (diff, suite) with their exit codes for what it throws: 69
/// for a missing module, else 4 (0-3 are verdicts), with a JSON document when `json`.
int withComparisonExitCodes(bool json, const std::function<int()>& command);

struct SuiteArgs {
  std::string suite;        // the suite file
  bool update = false, json = false;
  std::string report, junit, annotations, output;
  int jobs = 1;
};
int runSuite(const SuiteArgs& args);
/// runSuite with its errors as diff's: a suite that cannot run is exit 4 (0-3 are verdicts).
int runSuiteCommand(const SuiteArgs& args);
/// diff --json's document for a command line it refused (exit 4).
void printDiffUsageJson(const std::string& message);

struct PreviewArgs {
  std::string pattern;                // frames with a run of '#'
  std::optional<std::string> frames;  // none: every frame on disk
  std::string output;                 // .png, .gif, .mp4
  double fps = 24;
  int columns = 0, width = 0;
};
int runPreview(const PreviewArgs& args);
/// The line on stderr that says what a preview holds and where it went.
std::string previewLine(const PreviewSummary& summary, const std::string& output);
int runValidate(const std::string& scene, const std::string& pathMap, std::uint64_t maxTriangles = kDefaultMaxTriangles);

/// Loads `scene` through the path mapping rules in `pathMap` (none when empty): the scene
/// file's own path first, then the paths in it; `pattern`, if given, too.
SceneDesc loadMappedScene(const std::string& scene, const std::string& pathMap, std::string* pattern = nullptr,
                          const LoadLimits& limits = {});
int runTransforms(const TransformsArgs& args);

/// Prints "ERROR: message" on stderr: the stable prefix farm error regexes look for.
void printError(const std::string& message);

}  // namespace spindle::cli
