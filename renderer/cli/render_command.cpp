// `spindle render`: the frame loop of a workstation or a farm task. Each frame is
// rendered, written under a temporary name and renamed; failures are reported and the
// other frames still written; the exit code says whether every frame is on disk.
#include <sys/resource.h>

#include <csignal>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <future>
#include <memory>
#include <optional>
#include <set>
#include <system_error>

#include "cli/commands.h"
#include "cli/progress.h"
#include "cli/signals.h"
#include "json.h"
#include "spindle/atomic_file.h"
#include "spindle/frame_spec.h"
#include "spindle/image_io.h"
#include "spindle/output_path.h"
#include "spindle/renderer.h"
#include "spindle/scene_loader.h"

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

struct WriteResult {
  std::string error;         // empty: written
  bool outOfMemory = false;  // the encoder's buffers could not be allocated
};

struct FrameRecord {
  int frame;
  std::string status;  // rendered, skipped, failed
  double seconds = 0, raysPerSecond = 0;
};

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
    std::ofstream f(tmp, std::ios::binary);
    f << out;
    f.close();
    if (!f) throw RenderError("cannot write stats file '" + path + "'");
  });
}

int renderWithArgs(const RenderArgs& a);

}  // namespace

int runRender(const RenderArgs& a) {
  try {
    return renderWithArgs(a);
  } catch (const std::exception& e) {
    // Farm managers that read --progress json see why the run never started, on stdout
    // too (stderr gets the ERROR: line from main).
    if (a.progress == "json") {
      std::printf("{\"event\": \"error\", \"frame\": null, \"message\": %s}\n{\"event\": \"end\", \"exit_code\": %d, "
                  "\"rendered\": 0, \"skipped\": 0, \"failed\": 0}\n",
                  json::string(e.what()).c_str(), exitCodeFor(e));
      std::fflush(stdout);
    }
    throw;
  }
}

namespace {

int renderWithArgs(const RenderArgs& a) {
  installSignalHandlers();
  SceneDesc scene = loadSceneFile(a.scene);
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

  std::vector<FrameRecord> records;
  int rendered = 0, skipped = 0, failed = 0;
  int exitCode = kExitOk;

  // A frame's writer starts with its render and encodes rows as they become final; what
  // is left (the last rows, fsync, rename) overlaps the next frame's render. Frames are
  // reported in order, each before the one after it is handed over, so a stop never
  // leaves more than one frame to finish.
  struct Pending {
    int frame;
    std::vector<std::string> paths;
    FrameStats stats;
    std::future<WriteResult> written;
  };
  std::optional<Pending> pending;
  auto fail = [&](int frame, const std::string& error) {
    const std::string msg = "frame " + std::to_string(frame) + ": " + error;
    printError(msg);
    progress.error(frame, msg);
    records.push_back({frame, "failed"});
    ++failed;
  };
  // A frame there is not the memory for: the frames after it would fail alike,
  // so the run stops and asks to be run again (on another machine, or later).
  bool outOfMemory = false;
  auto collect = [&] {
    if (!pending) return;
    const WriteResult result = pending->written.get();
    const std::string& error = result.error;
    const int frame = pending->frame;
    outOfMemory |= result.outOfMemory;
    if (error.empty()) {
      const double seconds = pending->stats.seconds;
      const double rps = seconds > 0 ? static_cast<double>(pending->stats.rays()) / seconds : 0;
      if (progressMode != ProgressMode::None) {  // none: errors only
        std::string where;
        for (const std::string& p : pending->paths) where += (where.empty() ? "" : ", ") + p;
        std::fprintf(stderr, "frame %d: %.3f s, %.2f Mrays/s, %s\n", frame, seconds, rps / 1e6, where.c_str());
        std::fflush(stderr);
      }
      progress.frameDone({frame, pending->paths, seconds, rps});
      records.push_back({frame, "rendered", seconds, rps});
      ++rendered;
    } else {
      fail(frame, error);
    }
    pending.reset();
  };

  for (size_t i = 0; i < frames.size(); ++i) {
    const int frame = frames[i];
    if (stopRequested() || outOfMemory) break;
    if (finishRequested()) {
      exitCode = kExitRequeue;
      break;
    }
    bool allExist = true, anyExists = false;
    for (const auto& p : paths[i]) {
      const bool e = regularFileExists(p);
      allExist &= e;
      anyExists |= e;
    }
    if (a.skipExisting && allExist) {
      collect();
      progress.frameSkipped(frame, paths[i]);
      records.push_back({frame, "skipped"});
      ++skipped;
      continue;
    }
    if (a.noOverwrite && anyExists) {
      collect();
      fail(frame, "'" + paths[i][0] + "' exists and --no-overwrite is set; left untouched");
      continue;
    }
    try {
      // The frame's writer starts with the render and encodes rows as they become final
      // (RowProgress); the previous frame's write has had this render's time to finish.
      // The writer gets the render's thread count for what is left at the end.
      std::shared_ptr<Framebuffer> fb;
      try {
        fb = std::make_shared<Framebuffer>(renderer.newFramebuffer());
      } catch (const ResourceError&) {
        if (!pending) throw;
        // The frame before it still holds its buffers while it is written: wait for that,
        // and try again with them freed (one frame in memory at a time).
        collect();
        fb = std::make_shared<Framebuffer>(renderer.newFramebuffer());
      }
      auto rows = std::make_shared<RowProgress>(fb->height);
      const FrameMetadata meta{frame, scene.timeOfFrame(frame), scene.render.samples, scene.render.seed, scene.contentHash};
      const std::vector<std::string> framePaths = paths[i];
      const RenderSettings settings = scene.render;
      const int encodeThreads = renderer.threads();
      auto write = [fb, rows, meta, framePaths, formats, settings, encodeThreads]() -> WriteResult {
        try {
          for (size_t k = 0; k < formats.size(); ++k)
            writeAtomically(framePaths[k], [&](const std::string& tmp) {
              writeImage(tmp, formats[k], *fb, settings, meta, encodeThreads, rows.get());
            });
        } catch (const FrameAbandoned&) {
          return {};  // nothing to tell: the render's own error (or the stop) is reported
        } catch (const ResourceError& e) {
          return {e.what(), true};
        } catch (const std::bad_alloc&) {
          return {"out of memory while writing the frame", true};
        } catch (const std::exception& e) {
          return {e.what(), false};
        }
        return {};
      };
      std::future<WriteResult> written;
      try {
        written = std::async(std::launch::async, write);
      } catch (const std::system_error&) {
        // No thread to be had (a memory or process limit): write after the render instead.
        written = std::async(std::launch::deferred, write);
      }
      FrameStats stats;
      try {
        renderer.renderInto(frame, *fb, &stats, &stopRequested(), rows.get());
      } catch (...) {
        written.wait();  // it sees the frame abandoned and removes its temporary
        throw;
      }
      collect();
      pending = Pending{frame, framePaths, stats, std::move(written)};
    } catch (const RenderCancelled&) {
      break;
    } catch (const ResourceError& e) {
      collect();
      fail(frame, e.what());
      outOfMemory = true;
    } catch (const RenderError& e) {
      collect();
      fail(frame, e.what());
    }
  }
  collect();  // a frame being written when a stop came is finished and kept
  if (stopRequested()) exitCode = stopSignal() == SIGINT ? kExitInterrupted : kExitTerminated;
  else if (outOfMemory) exitCode = kExitRetry;
  else if (exitCode == kExitOk && failed > 0) exitCode = kExitFrameFailed;
  if (exitCode == kExitOk) {
    // 0 only when every requested frame is on disk now.
    for (const auto& ps : paths)
      for (const auto& p : ps)
        if (!regularFileExists(p)) exitCode = kExitFrameFailed;
  }
  if (stopRequested()) printError(std::string("stopped by ") + (stopSignal() == SIGINT ? "SIGINT" : "SIGTERM") +
                                  "; finished frames are kept, the frame in progress was discarded");
  if (exitCode == kExitRequeue && !outOfMemory)
    printError("SIGUSR1: stopped after the frame in progress; exit 75 asks the scheduler to requeue");
  if (outOfMemory)
    printError("stopped: a frame did not fit in the memory this process may use (see above); exit 75 asks to run the rest "
               "again, where more is available");
  progress.end(exitCode, rendered, skipped, failed);
  if (!a.statsFile.empty()) {
    try {
      writeStats(a.statsFile, a.scene, renderer.threads(), renderer.shadingIsa(), renderer.buildSeconds(), records, exitCode);
    } catch (const RenderError& e) {
      printError(e.what());
      if (exitCode == kExitOk) exitCode = kExitFrameFailed;
    }
  }
  return exitCode;
}

}  // namespace

}  // namespace spindle::cli
