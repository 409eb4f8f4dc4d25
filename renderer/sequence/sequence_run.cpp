// Running a sequence (sequence.h): the frame loop of a workstation or a farm task. Each
// frame is rendered, written under a temporary name and renamed; failures are told and
// the other frames still written; the exit code says whether every frame is on disk.
#include <ctime>
#include <filesystem>
#include <future>
#include <memory>
#include <optional>
#include <string>
#include <system_error>

#include "sequence/frame_metadata.h"
#include "sequence/frame_order.h"
#include "sequence/stats_file.h"
#include "spindle/sequence/frame_check.h"
#include "spindle/support/atomic_file.h"
#include "spindle/sequence/sequence.h"
#include "spindle/support/process_limits.h"
#include "spindle/trace/renderer.h"

namespace fs = std::filesystem;

namespace spindle {

double FrameRecord::raysPerSecond() const {
  return stats.seconds > 0 ? static_cast<double>(stats.rays()) / stats.seconds : 0;
}

const char* statusName(FrameRecord::Status status) {
  switch (status) {
    case FrameRecord::Status::Rendered: return "rendered";
    case FrameRecord::Status::Skipped: return "skipped";
    case FrameRecord::Status::Failed: return "failed";
  }
  return "failed";
}

namespace {

bool regularFileExists(const std::string& path) {
  std::error_code ec;
  return fs::is_regular_file(path, ec);
}

/// What a thread's start maps: its stack (glibc's default, 8 MiB).
constexpr std::uint64_t kThreadStack = 8 << 20;

bool isSet(const std::atomic<bool>* flag) { return flag && flag->load(); }

std::string threadLimitMessage(const std::exception& e) {
  return std::string("cannot start a thread (") + e.what() + "): a process, memory or address-space limit" + memoryLimitsNote();
}

/// A frame's memory failure: the task's size (78) when a limit is in force that `need`
/// (the frame's buffers, a thread's stack) does not fit beside what is used now; else
/// one that a retry may fix (75).
FailureKind memoryFailure(std::uint64_t need, std::string& message, const std::exception* error = nullptr) {
  if (dynamic_cast<const ResourcesTooSmall*>(error)) return FailureKind::TooSmall;  // said so already
  const std::optional<MemoryLimit> limit = memoryLimit();
  if (!limit || limit->used + need <= limit->bytes) return FailureKind::Retry;
  message = "the task's resources are too small: " + message;
  return FailureKind::TooSmall;
}

FrameRecord failedFrame(const PlannedFrame& f, const std::string& error, FailureKind kind) {
  FrameRecord r{FrameRecord::Status::Failed, f.frame, f.paths};
  r.error = error;
  r.failure = kind;
  return r;
}

/// The exit code from what was told: a stop's; else the worst failure, bad input and
/// permanent failures before those a retry may fix; 0 only when every file is there now.
int exitCodeOf(const SequencePlan& plan, const FrameOrder::Totals& t, bool stopped, bool requeued, const StopRequests& requests) {
  if (stopped) return requests.stopExitCode ? requests.stopExitCode() : kExitTerminated;
  if (t.badInput) return kExitUsage;
  if (t.tooSmall) return kExitResourcesTooSmall;
  if (t.permanent) return kExitFrameFailed;
  if (t.retry || requeued) return kExitRetry;
  for (const PlannedFrame& f : plan.frames)
    for (const std::string& p : f.paths)
      if (!regularFileExists(p)) return kExitFrameFailed;
  return kExitOk;
}

/// What the last line of the run says; empty when all went well.
std::string whyOf(const SequencePlan& plan, const FrameOrder::Totals& t, int exitCode, bool stopped, bool discarded, bool requeued,
                  const StopRequests& requests) {
  if (stopped)
    return "stopped by " + (requests.stopName ? requests.stopName() : std::string("a stop request")) + "; finished frames are kept" +
           (discarded ? ", the frame in progress was discarded" : "");
  if (t.failed > 0) {
    const size_t told = static_cast<size_t>(t.rendered + t.skipped + t.failed);
    return std::to_string(t.failed) + " of " + std::to_string(plan.frames.size()) + " frames failed (first: " + t.firstFailure + ")" +
           (told < plan.frames.size() ? "; the run stopped there" : "") + "; exit " + std::to_string(exitCode) +
           (exitCode == kExitRetry   ? ": run the rest again, where there is the memory, space, mount or folder they need"
            : exitCode == kExitUsage ? ": the output cannot be written there (fix it first)"
            : exitCode == kExitResourcesTooSmall ? ": give the task more memory; another attempt under the same limit fails the same way"
                                     : ": running again will not help without a change");
  }
  if (requeued) return "SIGUSR1: stopped after the frame in progress; exit 75 asks the scheduler to requeue";
  return "";
}

}  // namespace

SequenceResult runSequence(const SequencePlan& plan, const SceneDesc& scene, Renderer& renderer, SequenceObserver& observer,
                           const StopRequests& requests, const FrameFileWriter& writer) {
  // Temporaries that an earlier run left behind (killed with SIGKILL, say) in the folders
  // this run writes to: removed when no process holds their lock.
  for (const std::string& folder : plan.folders)
    for (const std::string& stale : removeStaleTemporaries(folder)) observer.staleTemporaryRemoved(stale);

  observer.started(static_cast<int>(plan.frames.size()), renderer.threads(), renderer.buildSeconds());
  FrameOrder order(observer, plan.frames.size());
  // A frame's writer starts with its render, encodes rows as they become final and, once
  // its files are in place, posts the frame (told in plan order). What is left of it (the
  // last rows, fsync, rename) overlaps the next frame's render; at most one earlier write
  // is still going when a frame starts, so two frames at most are in memory, and a stop
  // leaves at most one frame to finish.
  std::optional<std::future<void>> previousWrite;
  auto waitForPreviousWrite = [&] {
    if (previousWrite) previousWrite->get(), previousWrite.reset();
  };
  bool requeued = false, discarded = false;
  const std::atomic<bool>* cancel = requests.stop;
  for (size_t i = 0; i < plan.frames.size(); ++i) {
    const PlannedFrame& planned = plan.frames[i];
    // A failure that a run elsewhere may not have (memory, space, a lost mount) would
    // meet the frames after it too: stop, and let the task run again.
    if (isSet(requests.stop) || order.retryRequested()) break;
    if (isSet(requests.finish)) {
      requeued = true;
      break;
    }
    bool allExist = true;
    std::string existing;  // the first file already there
    for (const std::string& p : planned.paths) {
      const bool e = regularFileExists(p);
      allExist = allExist && e;
      if (e && existing.empty()) existing = p;
    }
    // --skip-existing: a frame is done when its files are this frame, whole; one that is
    // stale or damaged is rendered again (atomically, as any frame), and says so.
    std::string replaced;
    if (plan.existing == ExistingFiles::Skip && !existing.empty()) {
      const FrameVerdict verdict = verifyFrame(scene, planned.frame, planned.paths, plan.formats);
      if (verdict.state == FrameState::Ok) {
        order.post(i, FrameRecord{FrameRecord::Status::Skipped, planned.frame, planned.paths});
        continue;
      }
      if (verdict.state != FrameState::Missing) replaced = std::string(frameStateName(verdict.state)) + ": " + verdict.reason();
    }
    if (plan.existing == ExistingFiles::SkipAny && allExist) {
      order.post(i, FrameRecord{FrameRecord::Status::Skipped, planned.frame, planned.paths});
      continue;
    }
    if (plan.existing == ExistingFiles::Refuse && !existing.empty()) {
      order.post(i, failedFrame(planned, "'" + existing + "' exists and --no-overwrite is set; left untouched",
                                FailureKind::Permanent));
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
      FrameMetadata meta = frameMetadata(scene, planned.frame);
      if (plan.realDate) meta.writtenAt = static_cast<std::int64_t>(std::time(nullptr));
      const RenderSettings settings = scene.render;
      const int encodeThreads = renderer.threads();
      std::shared_future<FrameStats> statsKnown = stats->get_future().share();
      const std::vector<ImageFormat>& formats = plan.formats;
      auto write = [fb, rows, statsKnown, meta, planned, &formats, settings, encodeThreads, &order, &writer, i, replaced, &scene] {
        FrameRecord r = failedFrame(planned, "", FailureKind::Permanent);
        r.replaced = replaced;
        try {
          for (size_t k = 0; k < formats.size(); ++k)
            writeAtomically(planned.paths[k], [&](const std::string& tmp) {
              writer(tmp, formats[k], *fb, settings, meta, encodeThreads, rows.get());
            });
          r.status = FrameRecord::Status::Rendered;
          r.stats = statsKnown.get();
        } catch (const FrameAbandoned&) {
          return;  // nothing to tell: the render's own error (or the stop) is
        } catch (const ResourceError& e) {
          r.error = e.what(), r.failure = memoryFailure(framebufferBytes(scene.render), r.error, &e);
        } catch (const std::bad_alloc&) {
          r.error = "out of memory while writing the frame", r.failure = memoryFailure(framebufferBytes(scene.render), r.error);
        } catch (const IoError& e) {
          r.error = e.what(), r.failure = failureKindOf(e.errorNumber());
        } catch (const std::exception& e) {
          if (isThreadLimit(e)) r.error = threadLimitMessage(e), r.failure = memoryFailure(kThreadStack, r.error);
          else r.error = e.what(), r.failure = FailureKind::Permanent;
        }
        order.post(i, std::move(r));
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
        renderer.renderInto(planned.frame, *fb, &frameStats, cancel, rows.get());
      } catch (...) {
        stats->set_value({});
        written.wait();  // it sees the frame abandoned and removes its temporary
        throw;
      }
      stats->set_value(frameStats);
      waitForPreviousWrite();
      previousWrite = std::move(written);
    } catch (const RenderCancelled&) {
      discarded = true;
      break;
    } catch (const ResourceError& e) {
      waitForPreviousWrite();
      std::string message = e.what();
      const FailureKind kind = memoryFailure(framebufferBytes(scene.render), message, &e);
      order.post(i, failedFrame(planned, message, kind));
    } catch (const std::bad_alloc&) {
      // Memory for the frame's bookkeeping, or a thread: as for its buffers.
      waitForPreviousWrite();
      std::string message = "out of memory";
      const FailureKind kind = memoryFailure(framebufferBytes(scene.render), message);
      order.post(i, failedFrame(planned, message, kind));
    } catch (const std::exception& e) {
      if (isThreadLimit(e)) {
        // As for memory: the run stops here, and the task may run again (exit 75).
        waitForPreviousWrite();
        std::string message = threadLimitMessage(e);
        const FailureKind kind = memoryFailure(kThreadStack, message);
        order.post(i, failedFrame(planned, message, kind));
        continue;
      }
      // Whatever else a frame throws fails that frame: the run, its events, the stats
      // and the exit code go on as for any failed frame.
      order.post(i, failedFrame(planned, e.what(), FailureKind::Permanent));
    }
  }
  waitForPreviousWrite();  // a frame being written when a stop came is finished and kept

  const FrameOrder::Totals totals = order.totals();
  const bool stopped = isSet(requests.stop);
  SequenceResult result;
  result.exitCode = exitCodeOf(plan, totals, stopped, requeued, requests);
  result.rendered = totals.rendered, result.skipped = totals.skipped, result.failed = totals.failed;
  result.stopped = stopped;
  result.requeued = requeued;
  result.why = whyOf(plan, totals, result.exitCode, stopped, discarded, requeued, requests);
  result.records = totals.records;
  if (!plan.statsPath.empty()) {
    // The frames are on disk; the exit code says what a rerun (which skips them) can do
    // for the stats: the worse of the two, as for frames.
    auto worse = [&](int code) {
      if (result.exitCode == kExitOk || result.exitCode == kExitRetry) result.exitCode = code;
    };
    try {
      writeStatsFile(plan.statsPath,
                     {plan.sceneName, renderer.threads(), renderer.shadingIsa(), renderer.buildSeconds(), result.exitCode,
                      renderer.assetStats(), plan.taskIndex},
                     result.records);
    } catch (const IoError& e) {
      observer.statsFailed(e.what());
      const FailureKind kind = failureKindOf(e.errorNumber());
      worse(kind == FailureKind::Retry ? kExitRetry : kind == FailureKind::BadInput ? kExitUsage : kExitFrameFailed);
    } catch (const RenderError& e) {
      observer.statsFailed(e.what());
      worse(kExitFrameFailed);
    }
  }
  observer.ended(result);
  return result;
}

}  // namespace spindle
