#pragma once
/// A sequence of frames on disk, the farm contract: planning a run (every frame's paths,
/// what is on disk, what --skip-existing and --no-overwrite decide, the folders it
/// writes, a dry run's answer) and running it (each frame rendered while the one before
/// is written, stop requests, per-frame records, the exit code, the stats file), with
/// every event told through a SequenceObserver in frame order, the moment a frame's files
/// are in place. `spindle render` is a thin adapter over it.
#include <atomic>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "spindle/error.h"
#include "spindle/image/image_io.h"
#include "spindle/scene/scene.h"
#include "spindle/trace/renderer.h"

namespace spindle {

/// What to do with a frame whose files exist.
enum class ExistingFiles {
  Overwrite,  ///< render it again and replace them whole (the default)
  Skip,       ///< --skip-existing: a frame whose files are this frame, whole (frame_check.h), is done
  SkipAny,    ///< --skip-existing=any: a frame whose every file exists is done, whatever they hold
  Refuse,     ///< --no-overwrite: a frame with any file there fails, the files untouched
};

/// A farm task's share of the frames: chunk `index` (the first task's is `indexBase`) when
/// they are cut into chunks of `size` (frame_spec.h, chunkOfFrames).
struct FrameChunk {
  int size = 1, index = 1, indexBase = 1;
};

struct SequenceRequest {
  std::vector<int> frames;   ///< in the order they render
  std::optional<FrameChunk> chunk;  ///< only this chunk of `frames` (--chunk-size, --task-index)
  std::string pattern;       ///< output pattern ('#' runs: the frame number)
  /// Where the pattern was written (the scene's `output`), for its errors; none when it
  /// came from the command line.
  SourceLoc patternLoc;
  std::string formatList;    ///< `--format exr,png`; empty: the pattern's extension
  ExistingFiles existing = ExistingFiles::Overwrite;
  std::string statsFile;     ///< empty: none
  std::string sceneName;     ///< the scene's path, for the stats file
  bool realDate = false;     ///< --real-date: headers carry the time of writing (FrameMetadata::writtenAt)
};

/// One output file as the plan sees it now: what the run would do with it.
enum class FileAction { Render, Overwrite, Skip, Refuse };
/// "render", "overwrite", "skip (exists)", "error (exists)": the dry run's words.
const char* fileActionName(FileAction action);

struct PlannedFrame {
  int frame = 0;
  std::vector<std::string> paths;  ///< absolute, one per format
};

struct SequencePlan {
  std::vector<ImageFormat> formats;
  std::vector<PlannedFrame> frames;
  std::vector<std::string> folders;  ///< every folder the run writes to, the stats file's too
  ExistingFiles existing = ExistingFiles::Overwrite;
  std::string statsPath;             ///< absolute; empty: none
  std::string sceneName;
  std::optional<int> taskIndex;      ///< the chunk's task index (--task-index), for the stats file
  bool realDate = false;
};

/// Plans `request`: every frame's paths, decided before anything renders. Touches
/// nothing. Throws UsageError (SceneError at patternLoc when the pattern is the scene's)
/// for a pattern or --format that cannot write these frames, and for a --stats path that
/// is a folder.
SequencePlan planSequence(const SequenceRequest& request);

/// Throws UsageError naming the first folder of `plan` that files cannot be written to
/// (read-only, no permission, a file in the way). With `create`, makes the folders and
/// probes them; without (a dry run), touches nothing.
void checkFolders(const SequencePlan& plan, bool create);

/// A dry run: what would happen to every file now, in plan order.
struct DryRunFile {
  int frame;
  std::string path;
  FileAction action;
  std::string replaces;  ///< Overwrite under --skip-existing: "stale: why" or "damaged: why"
};
struct DryRun {
  std::vector<DryRunFile> files;
  int render = 0, skip = 0, refuse = 0;  ///< frames
  int exitCode = kExitOk;                ///< what the run would end with (1: a refusal)
};
/// `scene` (with the run's overrides) judges the files on disk under --skip-existing.
DryRun dryRun(const SequencePlan& plan, const SceneDesc& scene);

/// How one frame ended, as told to the observer and kept in the stats.
struct FrameRecord {
  enum class Status { Rendered, Skipped, Failed } status = Status::Rendered;
  int frame = 0;
  std::vector<std::string> paths;  ///< absolute
  FrameStats stats;                ///< Rendered
  std::string error;               ///< Failed: why
  /// Rendered under --skip-existing over files that were not this frame: "stale: why" or
  /// "damaged: why" (frame_check.h); empty otherwise.
  std::string replaced;
  FailureKind failure = FailureKind::Permanent;
  double raysPerSecond() const;
};
const char* statusName(FrameRecord::Status status);  ///< "rendered", "skipped", "failed"

struct SequenceResult {
  int exitCode = kExitOk;
  int rendered = 0, skipped = 0, failed = 0;
  bool stopped = false;   ///< a stop request ended it (the frame in progress discarded)
  bool requeued = false;  ///< a finish request ended it after a frame (exit 75)
  /// Empty when all went well; else what the last line of the run should say.
  std::string why;
  std::vector<FrameRecord> records;  ///< in plan order, those told
};

/// What a run tells as it goes. Calls come from the thread that renders or from a
/// writer thread, never two at once, and in plan order.
class SequenceObserver {
 public:
  virtual ~SequenceObserver() = default;
  /// A temporary file that a killed run left in an output folder was removed.
  virtual void staleTemporaryRemoved(const std::string& path) { (void)path; }
  /// The renderer is built; frames follow.
  virtual void started(int frames, int threads, double buildSeconds) { (void)frames, (void)threads, (void)buildSeconds; }
  /// One frame ended: its files are in place, or it was skipped, or it failed.
  virtual void frameEnded(const FrameRecord& record) { (void)record; }
  /// The stats file could not be written (the frames are on disk).
  virtual void statsFailed(const std::string& message) { (void)message; }
  /// The run's end.
  virtual void ended(const SequenceResult& result) { (void)result; }
};

/// Requests from outside (signal handlers), polled by the run.
struct StopRequests {
  /// Set: stop soon; the frame rendering is discarded, one being written is finished.
  const std::atomic<bool>* stop = nullptr;
  /// Set: finish the frame in progress, then stop with kExitRetry (SIGUSR1: requeue me).
  const std::atomic<bool>* finish = nullptr;
  /// The exit code of a stop (130 for SIGINT, 143 for SIGTERM); 143 when not given.
  std::function<int()> stopExitCode;
  /// How a stop is named in the result's `why` ("SIGTERM").
  std::function<std::string()> stopName;
};

/// Writes one frame's file (at the exact path given: writeAtomically is around it):
/// writeImage's signature. Tests replace it to fail or to stop on cue.
using FrameFileWriter = std::function<void(const std::string& path, ImageFormat format, const Framebuffer& fb,
                                           const RenderSettings& settings, const FrameMetadata& meta, int threads,
                                           RowProgress* rows)>;

/// Runs `plan` with `renderer` (built from `scene`). Removes stale temporaries from its
/// folders first (checkFolders must have passed). Each frame renders while the one before
/// is written; after a failure a run elsewhere may not have (memory, space, a lost mount)
/// no further frame starts (the one rendering meanwhile is still finished and written).
/// Anything a frame throws fails that frame, not the run. Exit code: a stop's; else the worst failure, 2
/// (bad input) over 1 (permanent) over 75 (retry), 75 after a finish request; 0 only when
/// every file of the plan is on disk at the end. Writes the stats file last.
SequenceResult runSequence(const SequencePlan& plan, const SceneDesc& scene, Renderer& renderer, SequenceObserver& observer,
                           const StopRequests& requests = {}, const FrameFileWriter& writer = writeImage);

}  // namespace spindle
