// `spindle render`: the command line's side of a sequence (sequence.h): its arguments
// checked and turned into a plan, a dry run printed, or the run with progress on the
// console and the exit code the sequence ends with.
#include <algorithm>
#include <filesystem>
#include <functional>
#include <memory>
#include <cstdio>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <string>

#include "cli/commands.h"
#include "spindle/scene/scene_assets.h"
#include "cli/progress.h"
#include "cli/signals.h"
#include "sequence/stats_file.h"
#include "spindle/image/image_io.h"
#include "spindle/scene/frame_spec.h"
#include "spindle/preview/preview.h"
#include "spindle/sequence/output_path.h"
#include "spindle/sequence/scene_check.h"
#include "spindle/sequence/sequence.h"
#include "spindle/support/process_limits.h"
#include "spindle/trace/renderer.h"
#include "support/json.h"
#include "support/process_heap.h"

namespace spindle::cli {

namespace {

ProgressMode parseProgress(const std::string& mode) {
  if (mode == "auto") return ProgressMode::Auto;
  if (mode == "bar") return ProgressMode::Bar;
  if (mode == "plain") return ProgressMode::Plain;
  if (mode == "json") return ProgressMode::Json;
  if (mode == "openjd") return ProgressMode::OpenJd;
  if (mode == "none") return ProgressMode::None;
  throw UsageError("--progress: unknown mode '" + mode + "' (expected auto, bar, plain, json, openjd, none)");
}

std::vector<int> resolveFrames(const RenderArgs& a, const SceneDesc& scene) {
  std::vector<int> frames;
  const bool blender = a.start || a.end || a.step;
  if (a.frames && blender) throw UsageError("--frames cannot be combined with -s/--start, -e/--end, -j/--step");
  if (a.frames) {
    frames = parseFrameSpec(*a.frames);
  } else if (blender) {
    const int s = a.start.value_or(scene.frames.frames.front());
    const int e = a.end.value_or(scene.frames.frames.back());
    const int j = a.step.value_or(1);
    if (j <= 0) throw UsageError("-j/--step must be positive");
    if (e < s) throw UsageError("-e/--end is before -s/--start");
    for (long long f = s; f <= e; f += j) frames.push_back(static_cast<int>(f));
  } else {
    frames = scene.frames.frames;
  }
  return frames;
}

int resolveThreads(int requested) {
  if (requested < 0) throw UsageError("--threads must be >= 0");
  if (requested > 0) return requested;
  if (const char* slurm = std::getenv("SLURM_CPUS_PER_TASK")) {
    const int n = std::atoi(slurm);
    if (n > 0) return std::min(n, availableCpus());
  }
  // A Slurm task given no --cpus-per-task has the CPUs its job holds on this node, which
  // a cluster without task affinity does not show in the affinity mask.
  if (std::getenv("SLURM_JOB_ID"))
    if (const char* node = std::getenv("SLURM_CPUS_ON_NODE")) {
      const int n = std::atoi(node);
      if (n > 0) return std::min(n, availableCpus());
    }
  return availableCpus();
}

void applyResolution(const std::string& text, RenderSettings& rs) {
  int w = 0, h = 0;
  char x = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || (x != 'x' && x != 'X'))
    throw UsageError("--resolution: expected WIDTHxHEIGHT such as 640x360, got '" + text + "'");
  if (w < 1 || h < 1 || w > 16384 || h > 16384)
    throw UsageError("--resolution " + text + ": width and height must be in [1, 16384]");
  rs.width = w;
  rs.height = h;
}

/// What `spindle render` prints as the run goes: progress lines on stdout, a line per
/// frame and the errors on stderr.
class ConsoleObserver : public SequenceObserver {
 public:
  ConsoleObserver(Progress& progress, ProgressMode mode, std::string scene)
      : progress_(progress), mode_(mode), scene_(std::move(scene)) {}

  void staleTemporaryRemoved(const std::string& path) override {
    progress_.stderrLine("removed stale temporary '" + path + "' (no process was writing it)");
  }
  void started(int, int threads, double buildSeconds) override { progress_.start(scene_, threads, buildSeconds); }
  void frameEnded(const FrameRecord& r) override {
    switch (r.status) {
      case FrameRecord::Status::Rendered: {
        const double seconds = r.stats.seconds, rps = r.raysPerSecond();
        if (mode_ != ProgressMode::None) {  // none: errors only
          std::string where;
          for (const std::string& p : r.paths) where += (where.empty() ? "" : ", ") + p;
          char line[96];
          std::snprintf(line, sizeof line, "frame %d: %.3f s, %.2f Mrays/s, ", r.frame, seconds, rps / 1e6);
          progress_.stderrLine(line + where + (r.replaced.empty() ? "" : " (rendered again: it was " + r.replaced + ")"));
        }
        progress_.frameDone(r);
        break;
      }
      case FrameRecord::Status::Skipped: progress_.frameSkipped(r.frame, r.paths); break;
      case FrameRecord::Status::Failed:
        progress_.stderrLine("ERROR: frame " + std::to_string(r.frame) + ": " + r.error);
        progress_.error(r.frame, r.error);  // the event names the frame itself
        break;
    }
  }
  void statsFailed(const std::string& message) override { progress_.stderrLine("ERROR: --stats: " + message); }
  void ended(const SequenceResult& r) override {
    // The last line on stderr says why the run ends as it does.
    if (!r.why.empty()) progress_.stderrLine("ERROR: " + r.why);
    exitCode_ = r.exitCode;
    std::string why = r.why;
    // What comes after a run whose frames are all on disk (--preview), before its end
    // event: a failure there is the run's last line, error event and exit code.
    if (r.exitCode == kExitOk && afterFrames_) {
      try {
        const std::string said = afterFrames_();
        if (mode_ != ProgressMode::None && !said.empty()) progress_.stderrLine(said);
      } catch (const std::exception& e) {
        why = std::string("--preview: ") + e.what() + " (the frames are on disk)";
        exitCode_ = exitCodeFor(e);
        progress_.stderrLine("ERROR: " + why);
        progress_.error(0, why);
      }
    }
    progress_.end(exitCode_, r.rendered, r.skipped, r.failed, why, exitCode_ != r.exitCode);
  }
  /// Runs after the last frame when every frame is on disk; returns a line to tell.
  void afterFrames(std::function<std::string()> f) { afterFrames_ = std::move(f); }
  int exitCode() const { return exitCode_; }

 private:
  Progress& progress_;
  ProgressMode mode_;
  std::string scene_;
  std::function<std::string()> afterFrames_;
  int exitCode_ = kExitOk;
};

int renderWithArgs(const RenderArgs& a);

}  // namespace

void reportFailedStart(const std::string& progress, const std::string& message, int exitCode, const std::string& progressFile) {
  std::FILE* out = progressFile.empty() ? stdout : std::fopen(progressFile.c_str(), "ae");
  if (!out) return;  // the file is what failed: main's ERROR: line says so
  if (progress == "json") {
    const std::string why = json::string(message);
    std::fprintf(out, "{\"event\": \"error\", \"frame\": null, \"message\": %s}\n{\"event\": \"end\", \"exit_code\": %d, "
                 "\"rendered\": 0, \"skipped\": 0, \"failed\": 0, \"message\": %s}\n",
                 why.c_str(), exitCode, why.c_str());
  } else if (progress == "openjd") {
    std::fprintf(out, "openjd_fail: %s\n", message.c_str());
  }
  std::fflush(out);
  if (out != stdout) std::fclose(out);
}

int runRender(const RenderArgs& a) {
  try {
    return renderWithArgs(a);
  } catch (const std::exception& e) {
    // Farm managers that read --progress json or openjd see why the run never started, on
    // stdout too (stderr gets the ERROR: line from main).
    reportFailedStart(a.progress, e.what(), exitCodeFor(e), a.progressFile);
    throw;
  }
}

namespace {

}  // namespace

PreparedRun prepareRun(const RenderArgs& args) {
  PreparedRun run;
  RenderArgs a = args;  // the output pattern goes through the path mapping too
  run.scene = loadMappedScene(a.scene, a.pathMap, &a.output, LoadLimits{a.maxTriangles});
  SceneDesc& scene = run.scene;
  std::vector<std::string>& warnings = run.warnings;  // the command line's; then the scene's (runWarnings)
  // Command-line overrides; each checked like the scene's own values.
  if (a.samples) {
    if (*a.samples < 1 || *a.samples > 65536) throw UsageError("--samples must be in [1, 65536] (got " + std::to_string(*a.samples) + ")");
    scene.render.samples = *a.samples;
    if (scene.render.minSamples > *a.samples)
      warnings.push_back("--samples " + std::to_string(*a.samples) + " is below the scene's render min_samples (" +
                         std::to_string(scene.render.minSamples) + "): every pixel takes " + std::to_string(*a.samples));
  }
  if (!a.resolution.empty()) applyResolution(a.resolution, scene.render);
  if (!a.integrator.empty()) {
    if (a.integrator != "direct" && a.integrator != "path") throw UsageError("--integrator: expected direct or path, got '" + a.integrator + "'");
    scene.render.integrator = a.integrator == "path" ? Integrator::Path : Integrator::Direct;
  }
  if (a.variancePass) {
    scene.render.passes.add(Pass::Variance);
    scene.render.exrPixelType = ExrPixelType::Float;
  }
  if (!a.skipExisting.empty() && a.noOverwrite) throw UsageError("--skip-existing and --no-overwrite exclude each other");
  if (!a.skipExisting.empty() && a.skipExisting != "ok" && a.skipExisting != "any")
    throw UsageError("--skip-existing=" + a.skipExisting + ": expected --skip-existing (frames that check ok) or --skip-existing=any");
  run.frames = resolveFrames(a, scene);

  SequenceRequest& request = run.request;
  request.frames = run.frames;
  if (a.chunkSize || a.taskIndex) {
    if (!a.chunkSize || !a.taskIndex)
      throw UsageError(std::string("--chunk-size and --task-index go together: ") + (a.chunkSize ? "--task-index" : "--chunk-size") +
                       " is missing");
    request.chunk = FrameChunk{*a.chunkSize, *a.taskIndex, a.indexBase.value_or(1)};
  } else if (a.indexBase) {
    throw UsageError("--index-base numbers the tasks of --chunk-size and --task-index, and neither is given");
  }
  request.pattern = a.output.empty() ? scene.output : a.output;
  if (a.output.empty()) request.patternLoc = scene.outputLoc;
  request.formatList = a.formats;
  request.existing = a.skipExisting == "any" ? ExistingFiles::SkipAny
                     : !a.skipExisting.empty() ? ExistingFiles::Skip
                     : a.noOverwrite           ? ExistingFiles::Refuse
                                               : ExistingFiles::Overwrite;
  request.statsFile = a.statsFile;
  request.sceneName = a.scene;
  request.realDate = a.realDate;
  run.plan = planSequence(request);
  // What each frame would fail on in the renderer, refused before any frame renders (a
  // dry run too): exit 2, as validate, rather than exit 1 after every frame has failed.
  std::vector<int> planned;
  for (const PlannedFrame& f : run.plan.frames) planned.push_back(f.frame);
  checkFrames(scene, planned);
  checkColorSettings(scene);  // (a name the config lacks: exit 2 at its key, before any frame)
  const std::vector<std::string> sceneWarnings = runWarnings(scene, run.plan.formats, run.frames);
  warnings.insert(warnings.begin(), sceneWarnings.begin(), sceneWarnings.end());
  return run;
}

void checkRunAssets(const PreparedRun& run) {
  // A frame's animated files, for the frames the run renders or verifies (not those
  // --skip-existing=any skips unseen); the still images: when the Renderer reads them.
  std::vector<int> needed;
  for (const PlannedFrame& f : run.plan.frames)
    if (run.request.existing != ExistingFiles::SkipAny || !std::all_of(f.paths.begin(), f.paths.end(), [](const std::string& p) {
          std::error_code ec;
          return std::filesystem::is_regular_file(p, ec);
        }))
      needed.push_back(f.frame);
  checkAnimatedAssets(run.scene, needed);
}

namespace {

/// The progress stream: stdout, or --progress-file opened for appending (a requeued
/// task's attempts follow each other in one file).
std::FILE* openProgress(const std::string& file) {
  if (file.empty()) return stdout;
  std::FILE* out = std::fopen(file.c_str(), "ae");
  if (!out) throw UsageError("--progress-file: cannot open '" + file + "' for appending: " + std::strerror(errno));
  return out;
}

int renderWithArgs(const RenderArgs& args) {
  installSignalHandlers();
  const RenderArgs& a = args;
  PreparedRun run = prepareRun(a);
  checkRunAssets(run);
  RenderOptions options;
  options.tileSize = a.tileSize;
  if (!a.embreeConfig.empty()) options.embreeConfig = a.embreeConfig;
  options.shadingIsa = a.shadingIsa;
  checkRenderOptions(options);
  const ProgressMode progressMode = parseProgress(a.progress);
  const int threads = resolveThreads(a.threads);
  const SceneDesc& scene = run.scene;
  const SequenceRequest& request = run.request;
  const SequencePlan& plan = run.plan;
  std::vector<int> planned;
  for (const PlannedFrame& f : plan.frames) planned.push_back(f.frame);
  // Warnings go with the progress: `--progress none` is errors only.
  if (progressMode != ProgressMode::None)
    for (const std::string& w : run.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
  std::FILE* progressOut = openProgress(a.progressFile);
  // --preview: what can be checked now is checked now (the output's type, ffmpeg), not
  // after an hour of frames.
  PreviewOptions preview;
  if (!a.preview.empty()) {
    const bool png = std::find(plan.formats.begin(), plan.formats.end(), ImageFormat::Png) != plan.formats.end();
    preview.pattern = patternForFormat(request.pattern, png ? ImageFormat::Png : plan.formats[0]);
    preview.frames = planned;
    preview.output = a.preview;
    preview.fps = scene.fps;
    checkPreview(preview, !a.dryRun);
  }
  for (ImageFormat f : plan.formats) prepareWriter(f, scene.render);
  // Every folder the run writes to must be writable before any frame renders: one error,
  // exit 2, instead of one per frame after each has rendered. A dry run creates nothing.
  checkFolders(plan, !a.dryRun);

  if (a.dryRun) {
    // What the run would do, and the exit code it would end with.
    Progress progress(progressMode, static_cast<int>(plan.frames.size()), progressOut);
    const DryRun dry = dryRun(plan, scene);
    for (const DryRunFile& f : dry.files) progress.planned(f.frame, f.path, fileActionName(f.action), f.replaces);
    // The memory a task of this run needs, for the scheduler's request (submit.sh
    // compares it with --mem); under a limit it does not fit, the run would end 78.
    const MemoryEstimate need = estimateMemory(scene, planned);
    if (progressMode != ProgressMode::Json && progressMode != ProgressMode::None)
      std::fprintf(stderr, "memory: about %s at peak (buffers %s a frame, meshes and BVH %s%s)\n", memorySizeText(need.resident).c_str(),
                   memorySizeText(need.buffers).c_str(), memorySizeText(need.meshes).c_str(),
                   sceneAssets(scene).empty() ? "" : (", textures " + memorySizeText(need.images) + " and OpenImageIO to read them").c_str());
    int exitCode = dry.exitCode;
    if (dry.render > 0) {
      try {
        checkMemoryFits(need);
      } catch (const ResourcesTooSmall& e) {
        printError(e.what());
        if (exitCode == kExitOk || exitCode == kExitFrameFailed) exitCode = kExitResourcesTooSmall;
      }
    }
    progress.plannedEnd(exitCode, dry.render, dry.skip, dry.refuse, need.resident);
    return exitCode;
  }

  options.threads = threads;
  // A farm task of a few frames pays its fresh pages in full: those of the meshes, the
  // Embree scenes and the writer go in huge pages (support/process_heap.h).
  constexpr size_t kShortTask = 8;
  if (plan.frames.size() <= kShortTask) adviseHeapForHugePages();
  // A frame that cannot fit the task's memory limit fails every attempt under it: exit
  // 78 before anything is built, not 75 (which a scheduler would requeue for ever).
  // Such an end, before any frame, is in the stats file too: the job report quotes it.
  auto toldInStats = [&](const std::exception& e) {
    if (plan.statsPath.empty()) return;
    try {
      writeStatsFile(plan.statsPath, {a.scene, threads, "", 0, exitCodeFor(e), {}, plan.taskIndex, e.what()}, {});
    } catch (const std::exception&) {
      // the run's own error is what it ends with
    }
  };
  std::unique_ptr<Renderer> built;
  try {
    checkMemoryFits(estimateMemory(scene, planned));
    try {
      built = std::make_unique<Renderer>(scene, options);
    } catch (const ResourcesTooSmall&) {
      throw;
    } catch (const ResourceError& e) {
      // Out of memory while building under a limit: the limit is what is too small.
      if (memoryLimit()) throw ResourcesTooSmall(std::string("the task's resources are too small: ") + e.what());
      throw;
    }
  } catch (const ResourceError& e) {
    toldInStats(e);
    throw;
  }
  Progress progress(progressMode, static_cast<int>(plan.frames.size()), progressOut);
  Renderer& renderer = *built;
  ConsoleObserver console(progress, progressMode, a.scene);
  const StopRequests requests = signalRequests(true);
  // OpenImageIO is loaded only after the frames, for the preview; a run that did not end
  // with every frame on disk writes none (its last line says why it ended).
  if (!a.preview.empty()) console.afterFrames([&] { return previewLine(writePreview(preview), preview.output); });
  runSequence(plan, scene, renderer, console, requests);
  return console.exitCode();
}

}  // namespace

}  // namespace spindle::cli
