// spindle: the command line. Parses arguments, dispatches, and maps errors to the
// documented exit codes (README.md). The work is done in the *_command.cpp files.
#include <CLI/CLI.hpp>

#include "cli/commands.h"
#include "spindle/error.h"
#include "spindle/image/image_diff.h"
#include "support/process_heap.h"

using namespace spindle;

namespace {

/// The last value of `flag` (`--progress json`, `--progress=json`) on a command line the
/// parser refused, as the parser would take it: so that a farm manager that asked for
/// JSON or OpenJD (and a --progress-file) hears why.
std::string lastValueOf(int argc, char** argv, const std::string& flag) {
  std::string value;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == flag && i + 1 < argc) value = argv[++i];
    else if (arg.rfind(flag + "=", 0) == 0) value = arg.substr(flag.size() + 1);
  }
  return value;
}

/// Whether `flag` is on the command line.
bool lastFlag(int argc, char** argv, const std::string& flag) {
  for (int i = 1; i < argc; ++i)
    if (argv[i] == flag) return true;
  return false;
}

/// Whole numbers as people and farm managers write them: decimal, leading zeros allowed
/// (a task index padded as 010 is ten). CLI11 reads 010 as octal (8) and 0x10 as hex
/// without a word, so every integer flag goes through this first.
const CLI::Validator kDecimal(
    [](std::string& text) -> std::string {
      const size_t digits = !text.empty() && (text[0] == '+' || text[0] == '-') ? 1 : 0;
      if (digits == text.size() || text.find_first_not_of("0123456789", digits) != std::string::npos)
        return "expected a whole number in decimal, got '" + text + "'";
      const size_t first = text.find_first_not_of('0', digits);
      text = (text[0] == '-' ? "-" : "") + (first == std::string::npos ? std::string("0") : text.substr(first));
      return "";
    },
    "INTEGER");

/// diff's criteria (the keys of a suite's `thresholds:` map, diff_thresholds.h).
void addThresholdFlags(CLI::App* cmd, cli::Thresholds& t, std::string& nanMatch) {
  cmd->add_option("--fail", t.fail, "A value fails when |a-b| exceeds this (default 1e-6)");
  cmd->add_option("--failrelative", t.failRelative, "... and |a-b| / mean(|a|,|b|) exceeds this (default 0)");
  cmd->add_option("--failpercent", t.failPercent, "The image fails when more than this % of pixels fail (default 0)");
  cmd->add_option("--hardfail", t.hardFail, "The image fails when any error exceeds this (default inf)");
  cmd->add_option("--warn", t.warn, "A value warns when |a-b| exceeds this (default 1e-6)");
  cmd->add_option("--warnrelative", t.warnRelative, "... and its relative difference exceeds this (default 0)");
  cmd->add_option("--warnpercent", t.warnPercent, "The image warns when more than this % of pixels warn (default 0)");
  cmd->add_option("--hardwarn", t.hardWarn, "The image warns when any error exceeds this (default inf)");
  cmd->add_option("--allowfailures", t.allowFailures, "Up to this many pixels may fail by any amount (default 0)")->transform(kDecimal);
  cmd->add_option("--fail-mean", t.failMean, "Fail when the colour's mean |a-b| (after --downsample/--blur) exceeds this");
  cmd->add_option("--warn-mean", t.warnMean, "Warn when the colour's mean |a-b| exceeds this");
  cmd->add_option("--fail-rms", t.failRms, "Fail when the colour's RMS error exceeds this");
  cmd->add_option("--warn-rms", t.warnRms, "Warn when the colour's RMS error exceeds this");
  cmd->add_option("--min-psnr", t.minPsnr, "Fail when the colour's PSNR (dB, peak 1) is below this");
  cmd->add_option("--warn-psnr", t.warnPsnr, "Warn when the colour's PSNR is below this");
  cmd->add_option("--downsample", t.downsample, "Image criteria after N x N box means")->transform(kDecimal);
  cmd->add_option("--blur", t.blur, "Image criteria after a Gaussian blur of this sigma (pixels)");
  cmd->add_option("--ztest", t.ztest, "Test the difference against both images' variance passes at this alpha (e.g. 0.01)");
  cmd->add_flag("--same-format", t.sameFormat, "A comparison that needs a conversion (PNG against EXR) is a mismatch (exit 3)");
  cmd->add_flag("--nan-match{*}", nanMatch,
                "NaN at the same pixel and channel of both images matches; --nan-match=CHANNELS only in those (default: fails)");
  cmd->add_flag("--perceptual,-p", t.perceptual, "Also Yee's perceptual test (idiff -p); fails past --failpercent");
}

}  // namespace

int main(int argc, char** argv) {
  setUpProcessHeap();
  CLI::App app{"Spindle: keyframe animation of surfaces of revolution, ray traced with Embree"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string("spindle ") + SPINDLE_VERSION);

  // A shape's mesh beyond this many triangles is refused before anything is meshed.
  const std::string maxTrianglesHelp = "Refuse a shape whose mesh would have more triangles (default 50000000)";
  const CLI::Validator atLeastOne(
      [](std::string& text) {
        const bool below = text.empty() || text[0] == '-' || text.find_first_not_of('0') == std::string::npos;
        return below ? std::string("must be at least 1 (got " + text + ")") : std::string();
      },
      "", "at least 1");
  std::string validateScene, validatePathMap;
  std::uint64_t validateMaxTriangles = kDefaultMaxTriangles;
  auto* validate = app.add_subcommand("validate", "Check a scene file as render would; render nothing");
  validate->add_option("scene", validateScene, "Scene file (YAML)")->required();
  validate->add_option("--path-map", validatePathMap, "OpenJD pathmapping-1.0 rules for the scene and its paths");
  validate->add_option("--max-triangles", validateMaxTriangles, maxTrianglesHelp)->transform(kDecimal)->check(atLeastOne);

  cli::TransformsArgs transforms;
  auto* transformsCmd = app.add_subcommand("transforms", "Print per-frame transforms as JSON lines");
  transformsCmd->add_option("scene", transforms.scene, "Scene file (YAML)")->required();
  transformsCmd->add_option("-f,--frames", transforms.frames, "Frames: 12, 1-48, 1-48:2, 1-10,20 (default: the scene's)");
  transformsCmd->add_option("--path-map", transforms.pathMap, "OpenJD pathmapping-1.0 rules for the scene and its paths");
  transformsCmd->add_option("--max-triangles", transforms.maxTriangles, maxTrianglesHelp)->transform(kDecimal)->check(atLeastOne);

  cli::RenderArgs render;
  int start = 0, end = 0, step = 1;
  std::string single;
  auto* renderCmd = app.add_subcommand("render", "Render frames to EXR and/or PNG files");
  // Wrapper scripts append flags to a base command line: the last one given wins.
  renderCmd->option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  renderCmd->add_option("scene", render.scene, "Scene file (YAML)")->required();
  auto* framesOpt = renderCmd->add_option("--frames", render.frames, "Frames: 12, 1-48, 1-48:2, 1-10,20 (default: the scene's)");
  auto* singleOpt = renderCmd->add_option("-f,--frame", single, "Frames, as --frames (Blender's -f: one frame, or a list)");
  auto* startOpt = renderCmd->add_option("-s,--start", start, "First frame (Blender-style, with -e and -j)")->transform(kDecimal);
  auto* endOpt = renderCmd->add_option("-e,--end", end, "Last frame")->transform(kDecimal);
  auto* stepOpt = renderCmd->add_option("-j,--step", step, "Frame step")->transform(kDecimal);
  renderCmd->add_option("-o,--output", render.output, "Output pattern; a run of # is the zero-padded frame number");
  renderCmd->add_option("--format", render.formats, "exr, png or exr,png (default: the output's extension)")
      ->check(CLI::Validator([](std::string& text) { return text.empty() ? std::string("expected exr, png or exr,png, got nothing") : std::string(); },
                             "", "not empty"));
  renderCmd->add_option("-t,--threads", render.threads, "Threads; 0 = the CPUs this process may use (or SLURM_CPUS_PER_TASK)")->transform(kDecimal);
  renderCmd->add_option("--samples", render.samples, "Samples per pixel (overrides the scene)")->transform(kDecimal);
  renderCmd->add_option("--integrator", render.integrator, "direct or path (overrides the scene's render.integrator)");
  renderCmd->add_option("--resolution", render.resolution, "WIDTHxHEIGHT (overrides the scene)");
  auto* skip = renderCmd->add_flag("--skip-existing{ok}", render.skipExisting,
                                   "A frame on disk that checks ok (this scene's, whole) is done; =any: any file there is");
  renderCmd->add_flag("--real-date", render.realDate,
                      "Date each frame's header (EXR capDate, PNG tIME) when it is written, not the fixed 2000:01:01 that makes "
                      "identical frames identical files");
  renderCmd->add_flag("--no-overwrite", render.noOverwrite, "A frame already on disk is an error (exit 1); it is left untouched")
      ->excludes(skip);
  renderCmd->add_option("--progress", render.progress, "auto, bar, plain, json, openjd or none");
  renderCmd->add_option("--progress-file", render.progressFile, "Append the progress stream to this file instead of stdout");
  renderCmd->add_option("--chunk-size", render.chunkSize, "Frames per farm task (with --task-index)")->transform(kDecimal);
  renderCmd->add_option("--task-index", render.taskIndex, "This task's index, e.g. $SLURM_ARRAY_TASK_ID (with --chunk-size)")->transform(kDecimal);
  renderCmd->add_option("--index-base", render.indexBase, "Index of the first task (default 1)")->transform(kDecimal);
  renderCmd->add_flag("--dry-run", render.dryRun, "Print the frames and paths that would be written; render nothing");
  renderCmd->add_option("--stats", render.statsFile, "Write a JSON summary (per-frame seconds, rays/s, peak memory)");
  renderCmd->add_option("--path-map", render.pathMap,
                        "OpenJD pathmapping-1.0 rules applied to the scene path, the output pattern and the scene's paths");
  renderCmd->add_option("--embree-config", render.embreeConfig, "Embree device configuration (default isa=avx2)");
  renderCmd->add_option("--shading-isa", render.shadingIsa,
                         "Build of Spindle's kernels: auto (default), baseline, avx2 or avx512; all give the same bits");
  renderCmd->add_option("--tile-size", render.tileSize, "Tile edge in pixels, a multiple of 4 (default 16)")->transform(kDecimal);
  renderCmd->add_option("--preview", render.preview,
                        "After the frames: a contact sheet (.png), GIF (.gif) or movie (.mp4) of them at the scene's fps");
  renderCmd->add_option("--max-triangles", render.maxTriangles, maxTrianglesHelp)->transform(kDecimal)->check(atLeastOne);
  framesOpt->excludes(singleOpt);

  cli::CheckArgs check;
  auto* checkCmd = app.add_subcommand("check", "Is every frame on disk, whole and this scene's? ok, missing, stale or damaged; exit 0 when all are ok");
  checkCmd->option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  checkCmd->add_option("scene", check.render.scene, "Scene file (YAML)")->required();
  checkCmd->add_option("--frames,-f", check.render.frames, "Frames: 12, 1-48, 1-48:2, 1-10,20 (default: the scene's)");
  int checkStart = 0, checkEnd = 0, checkStep = 1;
  auto* checkStartOpt = checkCmd->add_option("-s,--start", checkStart, "First frame (Blender-style, with -e and -j)")->transform(kDecimal);
  auto* checkEndOpt = checkCmd->add_option("-e,--end", checkEnd, "Last frame")->transform(kDecimal);
  auto* checkStepOpt = checkCmd->add_option("-j,--step", checkStep, "Frame step")->transform(kDecimal);
  checkCmd->add_option("-o,--output", check.render.output, "Output pattern, as render's");
  checkCmd->add_option("--format", check.render.formats, "exr, png or exr,png (default: the output's extension)");
  checkCmd->add_option("--samples", check.render.samples, "Samples per pixel the frames were rendered with (overrides the scene)")->transform(kDecimal);
  checkCmd->add_option("--resolution", check.render.resolution, "WIDTHxHEIGHT the frames were rendered at (overrides the scene)");
  checkCmd->add_option("--integrator", check.render.integrator, "direct or path, as the frames were rendered (overrides the scene)");
  checkCmd->add_option("--path-map", check.render.pathMap, "OpenJD pathmapping-1.0 rules, as render's");
  checkCmd->add_option("--chunk-size", check.render.chunkSize, "Frames per farm task: reports name each frame's task")->transform(kDecimal);
  checkCmd->add_option("--task-index", check.render.taskIndex, "Check only this task's chunk (with --chunk-size)")->transform(kDecimal);
  checkCmd->add_option("--index-base", check.render.indexBase, "Index of the first task (default 1)")->transform(kDecimal);
  checkCmd->add_option("--max-triangles", check.render.maxTriangles, maxTrianglesHelp)->transform(kDecimal)->check(atLeastOne);
  checkCmd->add_option("--stats-dir", check.statsDir, "A folder of the tasks' --stats files: each frame's seconds, task, attempt, error");
  checkCmd->add_option("--task-states", check.taskStates, "A file of 'TASK STATE [EXIT]' lines from the scheduler (sacct)");
  // Render's options that do not change a frame are taken and ignored, so that a farm
  // script can give check the render's own arguments.
  static std::string ignoredText;
  static int ignoredNumber = 0;
  for (const char* name : {"-t,--threads", "--tile-size"})
    checkCmd->add_option(name, ignoredNumber, "(render's; does not change a frame: ignored)")->transform(kDecimal)->group("Ignored");
  for (const char* name : {"--embree-config", "--shading-isa", "--stats", "--progress", "--progress-file"})
    checkCmd->add_option(name, ignoredText, "(render's; does not change a frame: ignored)")->group("Ignored");
  checkCmd->add_flag("--json", check.json, "One JSON document: {\"frames\": [{\"frame\", \"status\", \"reason\", ...}], ...}");

  cli::DiffArgs diff;
  auto* diffCmd = app.add_subcommand("diff", "Compare two images (or sequences) the way idiff does; exit 0 pass, 1 warn, 2 fail, 3 mismatch, 4 unreadable");
  diffCmd->option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  diffCmd->add_option("a", diff.a, "First image (or pattern with # and --frames)")->required();
  diffCmd->add_option("b", diff.b, "Second image (or pattern)")->required();
  diffCmd->add_option("--frames", diff.frames, "Compare these frames of two sequences (default: the frames on disk on either side)");
  addThresholdFlags(diffCmd, diff.thresholds, diff.nanMatch);
  diffCmd->add_option("--channels", diff.channels, "Compare only these channels, e.g. R,G,B or Z");
  diffCmd->add_option("--diff-image", diff.diffImage, "Write |A-B| (times --scale) here");
  diffCmd->add_option("--scale", diff.scale, "Scale of the diff image (default 1)");
  diffCmd->add_option("--report", diff.report, "Write an HTML report (index.html, report.json, images) into this folder");
  diffCmd->add_option("--junit", diff.junit, "Write JUnit XML here (a testcase per frame)");
  diffCmd->add_option("--annotations", diff.annotations, "github: a ::error/::warning line per failing or warning frame");
  diffCmd->add_flag("--json", diff.json, "Machine-readable report: one JSON document");

  cli::ExportMeshArgs exportMesh;
  cli::SuiteArgs suite;
  auto* suiteCmd = app.add_subcommand("suite", "Render a regression suite's scenes and compare each frame with its reference; exit codes as diff's");
  suiteCmd->option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  suiteCmd->add_option("suite", suite.suite, "The suite file (YAML: tests, references, output, thresholds)")->required();
  suiteCmd->add_flag("--update", suite.update, "Rewrite the references that fail, warn or are missing; remove those with no frame");
  suiteCmd->add_option("--report", suite.report, "Write one HTML report (a section per test) into this folder");
  suiteCmd->add_option("--junit", suite.junit, "Write JUnit XML here (a testsuite per test, a testcase per frame)");
  suiteCmd->add_option("--annotations", suite.annotations, "github: a ::error/::warning line per failing or warning frame");
  suiteCmd->add_flag("--json", suite.json, "One JSON document: {suite, summary, tests: [{name, scene, thresholds, summary, frames}]}");
  suiteCmd->add_option("--jobs,-j", suite.jobs, "Render and compare up to N tests at once (default 1)")->transform(kDecimal);
  suiteCmd->add_option("--output", suite.output, "Where the renders go (replaces the suite file's output)");

  auto* exportCmd = app.add_subcommand("export-mesh", "Write a frame's meshes, placed, as Wavefront OBJ (+ MTL of the diffuse colours)");
  exportCmd->option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  exportCmd->add_option("scene", exportMesh.scene, "Scene file (YAML)")->required();
  exportCmd->add_option("--frame,-f", exportMesh.frame, "The frame (may be fractional; default the scene's first)");
  exportCmd->add_option("-o,--output", exportMesh.output, "OUT.obj; OUT.mtl is written beside it")->required();
  exportCmd->add_option("--ground-size", exportMesh.groundSize, "Edge of the ground's square (default 200)");
  exportCmd->add_option("--path-map", exportMesh.pathMap, "OpenJD pathmapping-1.0 rules for the scene and its paths");
  exportCmd->add_option("--max-triangles", exportMesh.maxTriangles, maxTrianglesHelp)->transform(kDecimal)->check(atLeastOne);

  cli::PreviewArgs preview;
  auto* previewCmd = app.add_subcommand("preview", "A contact sheet (.png), animated GIF (.gif) or movie (.mp4) of rendered frames");
  previewCmd->option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  previewCmd->add_option("pattern", preview.pattern, "Frames: a path with a run of # (EXR or PNG)")->required();
  previewCmd->add_option("--frames", preview.frames, "Frames: 12, 1-48, 1-48:2 (default: every frame on disk)");
  previewCmd->add_option("-o,--output", preview.output, "sheet.png, anim.gif or movie.mp4")->required();
  previewCmd->add_option("--fps", preview.fps, "GIF and movie frame rate (default 24; a GIF stores round(100/fps) hundredths)");
  previewCmd->add_option("--columns", preview.columns, "Contact sheet columns (default up to 8)")->transform(kDecimal);
  previewCmd->add_option("--width", preview.width, "Thumbnail width of a sheet (default up to 200); frame width of a GIF or movie")->transform(kDecimal);

  try {
    app.parse(argc, argv);
    if (singleOpt->count()) render.frames = single;
    if (startOpt->count()) render.start = start;
    if (endOpt->count()) render.end = end;
    if (stepOpt->count()) render.step = step;
    if (checkStartOpt->count()) check.render.start = checkStart;
    if (checkEndOpt->count()) check.render.end = checkEnd;
    if (checkStepOpt->count()) check.render.step = checkStep;
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // One line, the last: it says why (the farm's contract), and where help is.
    const char* sub = diffCmd->parsed() ? "diff" : renderCmd->parsed() ? "render" : validate->parsed() ? "validate"
                      : transformsCmd->parsed() ? "transforms" : previewCmd->parsed() ? "preview"
                      : exportCmd->parsed() ? "export-mesh" : checkCmd->parsed() ? "check" : suiteCmd->parsed() ? "suite" : nullptr;
    cli::printError(std::string(e.what()) + " (see 'spindle " + (sub ? std::string(sub) + " " : "") + "--help')");
    // diff's 0-3 are verdicts (2 is "the images differ"): no comparison was made.
    if (diffCmd->parsed() || suiteCmd->parsed()) {
      bool json = false;
      for (int i = 1; i < argc; ++i) json |= std::string(argv[i]) == "--json";
      if (json) cli::printDiffUsageJson(e.what());
      return static_cast<int>(DiffVerdict::Unreadable);
    }
    if (checkCmd->parsed() && lastFlag(argc, argv, "--json")) cli::printCheckError(e.what(), kExitUsage);
    if (renderCmd->parsed()) cli::reportFailedStart(lastValueOf(argc, argv, "--progress"), e.what(), kExitUsage, lastValueOf(argc, argv, "--progress-file"));
    return kExitUsage;
  }

  try {
    if (*validate) return cli::runValidate(validateScene, validatePathMap, validateMaxTriangles);
    if (*renderCmd) return cli::runRender(render);
    if (*checkCmd) return cli::runCheck(check);
    if (*diffCmd) return cli::runDiff(diff);
    if (*suiteCmd) return cli::runSuiteCommand(suite);
    if (*transformsCmd) return cli::runTransforms(transforms);
    if (*previewCmd) return cli::runPreview(preview);
    if (*exportCmd) return cli::runExportMesh(exportMesh);
  } catch (const std::bad_alloc& e) {
    cli::printError("out of memory (another machine, or this one later, may have enough: exit 75 asks to run again)");
    return exitCodeFor(e);
  } catch (const std::exception& e) {
    cli::printError(e.what());
    return exitCodeFor(e);
  }
  return kExitUsage;
}
