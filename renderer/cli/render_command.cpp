// `spindle render`: the frame loop of a workstation or a farm task. Each frame is
// rendered, written under a temporary name and renamed; failures are reported and the
// other frames still written; the exit code says whether every frame is on disk.
#include <sys/resource.h>

#include <csignal>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <future>
#include <memory>
#include <optional>
#include <set>
#include <system_error>

#include "cli/commands.h"
#include "cli/frame_report.h"
#include "cli/progress.h"
#include "cli/signals.h"
#include "support/json.h"
#include "spindle/sequence/atomic_file.h"
#include "spindle/scene/frame_spec.h"
#include "spindle/image/image_io.h"
#include "spindle/sequence/output_path.h"
#include "spindle/trace/renderer.h"
#include "spindle/scene/scene_loader.h"

namespace fs = std::filesystem;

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
  if (a.chunkSize || a.taskIndex) {
    if (!a.chunkSize || !a.taskIndex)
      throw UsageError(std::string("--chunk-size and --task-index go together: ") + (a.chunkSize ? "--task-index" : "--chunk-size") +
                       " is missing");
    frames = chunkOfFrames(frames, *a.chunkSize, *a.taskIndex, a.indexBase);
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

bool regularFileExists(const std::string& path) {
  std::error_code ec;
  return fs::is_regular_file(path, ec);
}

long peakRssKiB() {
  struct rusage ru = {};
  getrusage(RUSAGE_SELF, &ru);
  return ru.ru_maxrss;
}

void writeStats(const std::string& path, const std::string& scene, int threads, const std::string& shadingIsa,
                double buildSeconds, const std::vector<FrameRecord>& records, int exitCode) {
  std::string out = "{\n  \"scene\": " + json::string(scene) + ",\n  \"threads\": " + std::to_string(threads) +
                    ",\n  \"shading_isa\": " + json::string(shadingIsa) +
                    ",\n  \"build_seconds\": " + json::number(buildSeconds) + ",\n  \"exit_code\": " + std::to_string(exitCode) +
                    ",\n  \"peak_rss_kib\": " + std::to_string(peakRssKiB()) + ",\n  \"frames\": [";
  for (size_t i = 0; i < records.size(); ++i) {
    const FrameRecord& r = records[i];
    out += std::string(i ? "," : "") + "\n    {\"frame\": " + std::to_string(r.frame) + ", \"status\": " + json::string(r.status) +
           ", \"seconds\": " + json::number(r.seconds) + ", \"rays_per_second\": " + json::number(r.raysPerSecond) + "}";
  }
  out += "\n  ]\n}\n";
  writeAtomically(path, [&](const std::string& tmp) {
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) throw IoError(std::strerror(errno), errno);
    int error = std::fwrite(out.data(), 1, out.size(), f) == out.size() ? 0 : errno;
    if (std::fclose(f) != 0 && error == 0) error = errno;
    if (error != 0) throw IoError(std::strerror(error), error);
  });
}

int renderWithArgs(const RenderArgs& a);

}  // namespace

void reportFailedStart(const std::string& progress, const std::string& message, int exitCode) {
  if (progress == "json") {
    const std::string why = json::string(message);
    std::printf("{\"event\": \"error\", \"frame\": null, \"message\": %s}\n{\"event\": \"end\", \"exit_code\": %d, "
                "\"rendered\": 0, \"skipped\": 0, \"failed\": 0, \"message\": %s}\n",
                why.c_str(), exitCode, why.c_str());
  } else if (progress == "openjd") {
    std::printf("openjd_fail: %s\n", message.c_str());
  }
  std::fflush(stdout);
}

int runRender(const RenderArgs& a) {
  try {
    return renderWithArgs(a);
  } catch (const std::exception& e) {
    // Farm managers that read --progress json or openjd see why the run never started, on
    // stdout too (stderr gets the ERROR: line from main).
    reportFailedStart(a.progress, e.what(), exitCodeFor(e));
    throw;
  }
}

namespace {

int renderWithArgs(const RenderArgs& args) {
  installSignalHandlers();
  RenderArgs a = args;  // the output pattern goes through the path mapping too
  SceneDesc scene = loadMappedScene(a.scene, a.pathMap, &a.output);
  // Command-line overrides; each checked like the scene's own values.
  if (a.samples) {
    if (*a.samples < 1 || *a.samples > 65536) throw UsageError("--samples must be in [1, 65536] (got " + std::to_string(*a.samples) + ")");
    scene.render.samples = *a.samples;
  }
  if (!a.resolution.empty()) applyResolution(a.resolution, scene.render);
  if (a.skipExisting && a.noOverwrite) throw UsageError("--skip-existing and --no-overwrite exclude each other");
  RenderOptions options;
  options.tileSize = a.tileSize;
  if (!a.embreeConfig.empty()) options.embreeConfig = a.embreeConfig;
  options.shadingIsa = a.shadingIsa;
  checkRenderOptions(options);
  const ProgressMode progressMode = parseProgress(a.progress);
  const std::vector<int> frames = resolveFrames(a, scene);
  const int threads = resolveThreads(a.threads);

  const std::string pattern = a.output.empty() ? scene.output : a.output;
  std::vector<ImageFormat> formats;
  try {
    formats = outputFormats(pattern, a.formats);
    checkFramesFit(pattern, frames.size());
    checkNativePath(pattern);
  } catch (const UsageError& e) {
    if (a.output.empty()) throw SceneError(scene.outputLoc, e.what());  // the scene's own output: where it is written
    throw;
  }
  // Every path of every frame, decided before anything renders.
  std::vector<std::vector<std::string>> paths;
  for (int f : frames) {
    std::vector<std::string> p;
    for (ImageFormat fmt : formats) {
      const std::string rel = expandOutputPattern(formats.size() > 1 || !a.formats.empty() ? patternForFormat(pattern, fmt) : pattern, f);
      p.push_back(fs::absolute(rel).lexically_normal().string());
    }
    paths.push_back(p);
  }

  for (ImageFormat f : formats) prepareWriter(f, scene.render);

  // Every folder the run writes to must be writable before any frame renders: one error,
  // exit 2, instead of one per frame after each has rendered. A dry run creates nothing.
  std::set<std::string> folders;
  for (const auto& ps : paths)
    for (const auto& p : ps) folders.insert(fs::path(p).parent_path().string());
  std::string statsPath;
  if (!a.statsFile.empty()) {
    statsPath = fs::absolute(a.statsFile).lexically_normal().string();
    std::error_code ec;
    if (fs::is_directory(statsPath, ec)) throw UsageError("--stats '" + a.statsFile + "' is a folder; give a file name");
    folders.insert(fs::path(statsPath).parent_path().string());
  }
  for (const std::string& folder : folders) {
    const std::string problem = writableFolderProblem(folder, !a.dryRun);
    if (!problem.empty())
      throw UsageError((!statsPath.empty() && folder == fs::path(statsPath).parent_path().string() ? "--stats folder '" : "output folder '") +
                       folder + "' " + problem);
  }

  if (a.dryRun) {
    // What the run would do, and the exit code it would end with.
    Progress plan(progressMode, static_cast<int>(frames.size()));
    int render = 0, skip = 0, failed = 0;
    for (size_t i = 0; i < frames.size(); ++i) {
      bool allExist = true, anyExists = false;
      for (const auto& p : paths[i]) {
        const bool e = regularFileExists(p);
        allExist &= e;
        anyExists |= e;
      }
      const bool skipped = a.skipExisting && allExist, refused = a.noOverwrite && anyExists;
      (skipped ? skip : refused ? failed : render)++;
      for (const auto& p : paths[i])
        plan.planned(frames[i], p, !regularFileExists(p) ? "render" : skipped ? "skip (exists)" : refused ? "error (exists)" : "overwrite");
    }
    const int code = failed > 0 ? kExitFrameFailed : kExitOk;
    plan.plannedEnd(code, render, skip, failed);
    return code;
  }

  // Temporaries that an earlier Spindle left behind (killed with SIGKILL, say) in the
  // folders this run writes to: removed when no process holds their lock.
  for (const std::string& folder : folders)
    for (const std::string& stale : removeStaleTemporaries(folder))
      std::fprintf(stderr, "removed stale temporary '%s' (no process was writing it)\n", stale.c_str());
  std::fflush(stderr);

  options.threads = threads;
  Progress progress(progressMode, static_cast<int>(frames.size()));
  Renderer renderer(scene, options);
  progress.start(a.scene, renderer.threads(), renderer.buildSeconds());

  FrameReport report(progress, progressMode, frames.size());
  // A frame's writer starts with its render, encodes rows as they become final and, once
  // its files are in place, tells the report (which keeps the frame list's order). What
  // is left of it (the last rows, fsync, rename) overlaps the next frame's render; at most
  // one earlier write is still going when a frame starts, so two frames at most are in
  // memory, and a stop leaves at most one frame to finish.
  std::optional<std::future<void>> previousWrite;
  auto waitForPreviousWrite = [&] {
    if (previousWrite) previousWrite->get(), previousWrite.reset();
  };
  auto failed = [&](size_t slot, int frame, const std::vector<std::string>& ps, const std::string& error, FailureKind kind) {
    FrameOutcome o{FrameOutcome::Kind::Failed, frame, ps};
    o.error = error;
    o.failure = kind;
    report.post(slot, std::move(o));
  };
  bool requeue = false;
  for (size_t i = 0; i < frames.size(); ++i) {
    const int frame = frames[i];
    // A failure that a run elsewhere may not have (memory, space, a lost mount) would
    // meet the frames after it too: stop, and let the task run again.
    if (stopRequested() || report.retryRequested()) break;
    if (finishRequested()) {
      requeue = true;
      break;
    }
    bool allExist = true, anyExists = false;
    for (const auto& p : paths[i]) {
      const bool e = regularFileExists(p);
      allExist &= e;
      anyExists |= e;
    }
    if (a.skipExisting && allExist) {
      report.post(i, FrameOutcome{FrameOutcome::Kind::Skipped, frame, paths[i]});
      continue;
    }
    if (a.noOverwrite && anyExists) {
      failed(i, frame, paths[i], "'" + paths[i][0] + "' exists and --no-overwrite is set; left untouched", FailureKind::Permanent);
      continue;
    }
    try {
      std::shared_ptr<Framebuffer> fb;
      try {
        fb = std::make_shared<Framebuffer>(renderer.newFramebuffer());
      } catch (const ResourceError&) {
        if (!previousWrite) throw;
        // The frame before it still holds its buffers while it is written: wait for that,
        // and try again with them freed (one frame in memory at a time).
        waitForPreviousWrite();
        fb = std::make_shared<Framebuffer>(renderer.newFramebuffer());
      }
      auto rows = std::make_shared<RowProgress>(fb->height);
      auto stats = std::make_shared<std::promise<FrameStats>>();
      const FrameMetadata meta{frame, scene.timeOfFrame(frame), scene.render.samples, scene.render.seed, scene.contentHash};
      const std::vector<std::string> framePaths = paths[i];
      const RenderSettings settings = scene.render;
      const int encodeThreads = renderer.threads();
      std::shared_future<FrameStats> statsKnown = stats->get_future().share();
      auto write = [fb, rows, statsKnown, meta, framePaths, formats, settings, encodeThreads, &report, i, frame] {
        FrameOutcome o{FrameOutcome::Kind::Failed, frame, framePaths};
        try {
          for (size_t k = 0; k < formats.size(); ++k)
            writeAtomically(framePaths[k], [&](const std::string& tmp) {
              writeImage(tmp, formats[k], *fb, settings, meta, encodeThreads, rows.get());
            });
          o.kind = FrameOutcome::Kind::Rendered;
          o.stats = statsKnown.get();
        } catch (const FrameAbandoned&) {
          return;  // nothing to tell: the render's own error (or the stop) is
        } catch (const ResourceError& e) {
          o.error = e.what(), o.failure = FailureKind::Retry;
        } catch (const std::bad_alloc&) {
          o.error = "out of memory while writing the frame", o.failure = FailureKind::Retry;
        } catch (const IoError& e) {
          o.error = e.what(), o.failure = failureKindOf(e.errorNumber());
        } catch (const std::exception& e) {
          o.error = e.what(), o.failure = FailureKind::Permanent;
        }
        report.post(i, std::move(o));
      };
      std::future<void> written;
      try {
        written = std::async(std::launch::async, write);
      } catch (const std::system_error&) {
        // No thread to be had (a memory or process limit): write after the render instead.
        written = std::async(std::launch::deferred, write);
      }
      FrameStats frameStats;
      try {
        renderer.renderInto(frame, *fb, &frameStats, &stopRequested(), rows.get());
      } catch (...) {
        stats->set_value({});
        written.wait();  // it sees the frame abandoned and removes its temporary
        throw;
      }
      stats->set_value(frameStats);
      waitForPreviousWrite();
      previousWrite = std::move(written);
    } catch (const RenderCancelled&) {
      break;
    } catch (const ResourceError& e) {
      waitForPreviousWrite();
      failed(i, frame, paths[i], e.what(), FailureKind::Retry);
    } catch (const RenderError& e) {
      failed(i, frame, paths[i], e.what(), FailureKind::Permanent);
    }
  }
  waitForPreviousWrite();  // a frame being written when a stop came is finished and kept

  // The exit code: a signal's; else the worst failure, bad input and permanent failures
  // before those a retry may fix; 0 only when every requested frame is on disk now.
  const FrameReport::Totals totals = report.totals();
  int exitCode = kExitOk;
  if (stopRequested()) exitCode = stopSignal() == SIGINT ? kExitInterrupted : kExitTerminated;
  else if (totals.badInput) exitCode = kExitUsage;
  else if (totals.permanent) exitCode = kExitFrameFailed;
  else if (totals.retry || requeue) exitCode = kExitRetry;
  if (exitCode == kExitOk)
    for (const auto& ps : paths)
      for (const auto& p : ps)
        if (!regularFileExists(p)) exitCode = kExitFrameFailed;
  // The last line on stderr says why the run ends as it does.
  std::string why;
  if (stopRequested()) {
    why = std::string("stopped by ") + (stopSignal() == SIGINT ? "SIGINT" : "SIGTERM") +
          "; finished frames are kept, the frame in progress was discarded";
  } else if (totals.failed > 0) {
    const int told = totals.rendered + totals.skipped + totals.failed;
    why = std::to_string(totals.failed) + " of " + std::to_string(frames.size()) + " frames failed (first: " + totals.firstFailure +
          ")" + (told < static_cast<int>(frames.size()) ? "; the run stopped there" : "") + "; exit " + std::to_string(exitCode) +
          (exitCode == kExitRetry  ? ": run the rest again, where there is the memory, space or mount they need"
           : exitCode == kExitUsage ? ": the output cannot be written there (fix it first)"
                                    : ": running again will not help without a change");
  } else if (requeue) {
    why = "SIGUSR1: stopped after the frame in progress; exit 75 asks the scheduler to requeue";
  }
  if (!why.empty()) printError(why);
  progress.end(exitCode, totals.rendered, totals.skipped, totals.failed, why);
  if (!a.statsFile.empty()) {
    try {
      writeStats(a.statsFile, a.scene, renderer.threads(), renderer.shadingIsa(), renderer.buildSeconds(), totals.records, exitCode);
    } catch (const IoError& e) {
      // The frames are on disk; what a rerun (which skips them) can do for the stats.
      printError(std::string("--stats: ") + e.what());
      const FailureKind kind = failureKindOf(e.errorNumber());
      if (exitCode == kExitOk || exitCode == kExitRetry)
        exitCode = kind == FailureKind::Retry ? kExitRetry : kind == FailureKind::BadInput ? kExitUsage : kExitFrameFailed;
    } catch (const RenderError& e) {
      printError(std::string("--stats: ") + e.what());
      if (exitCode == kExitOk || exitCode == kExitRetry) exitCode = kExitFrameFailed;
    }
  }
  return exitCode;
}

}  // namespace

}  // namespace spindle::cli
