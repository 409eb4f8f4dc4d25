// The sequence module without the executable: planning, skip-existing, no-overwrite,
// failed writes of each kind, stop requests during a frame's render and during its
// write, the order of the events, and the exit code of each.
#include <gtest/gtest.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "sequence/stats_file.h"
#include "spindle/scene/scene_loader.h"
#include "spindle/sequence/sequence.h"
#include "test_support.h"

using namespace spindle;
namespace fs = std::filesystem;

namespace {

const char* kScene = R"(render: {resolution: [32, 16], samples: 1, seed: 3}
frames: 1-4
camera: {position: [9, -12, 7], look_at: [0, 0, 1.5], fov: 35}
lights: [{type: point, position: [6, -4, 12], intensity: 400}]
materials: {clay: {color: [0.8, 0.75, 0.7]}}
ground: {height: 0, material: clay}
shapes: {diamond: {profile: [[1, 2], [2, 1], [3, 2], [2, 3]], closed: true, segments: 16}}
objects:
  - name: d
    shape: diamond
    material: clay
    rotation: {keys: [{frame: 1, axis: [0, 0, 1], angle: 0}, {frame: 4, axis: [0, 0, 1], angle: 90}]}
)";

/// Every event, as a line: "frame 2 rendered", "ended 0".
struct Recorder : SequenceObserver {
  std::vector<std::string> events;
  SequenceResult result;
  void frameEnded(const FrameRecord& r) override {
    events.push_back("frame " + std::to_string(r.frame) + " " + statusName(r.status));
  }
  void ended(const SequenceResult& r) override {
    events.push_back("ended " + std::to_string(r.exitCode));
    result = r;
  }
};

struct Fixture {
  test::TempDir dir;
  SceneDesc scene;
  Renderer renderer;
  explicit Fixture(const std::string& yaml = kScene) : scene(loadSceneFromString(yaml, "s.yaml")), renderer(scene, RenderOptions{}) {}

  SequencePlan plan(ExistingFiles existing = ExistingFiles::Overwrite, const std::string& stats = "") {
    SequenceRequest r;
    r.frames = {1, 2, 3, 4};
    r.pattern = (dir.path / "f_####.png").string();
    r.existing = existing;
    r.statsFile = stats;
    SequencePlan p = planSequence(r);
    checkFolders(p, true);
    return p;
  }
  std::string frame(int f) const {
    char name[32];
    std::snprintf(name, sizeof name, "f_%04d.png", f);
    return (dir.path / name).string();
  }
  size_t files() const { return static_cast<size_t>(std::distance(fs::directory_iterator(dir.path), fs::directory_iterator())); }
};

/// A writer that fails frame `failing` with `error` (errno), the others as writeImage.
FrameFileWriter failingAt(int failing, int error) {
  return [failing, error](const std::string& path, ImageFormat format, const Framebuffer& fb, const RenderSettings& s,
                          const FrameMetadata& meta, int threads, RowProgress* rows) {
    if (meta.frame == failing) {
      if (rows) rows->waitFor(fb.height);  // as a writer meets the disk: after the rows
      throw IoError("cannot write '" + path + "': " + std::strerror(error), error);
    }
    writeImage(path, format, fb, s, meta, threads, rows);
  };
}

/// A frame writer that raises `flag` when it starts writing frame `frame` (after that
/// frame's render, with `afterRender`), then writes as the real one does.
FrameFileWriter raisingAt(std::atomic<bool>& flag, int frame, bool afterRender = false) {
  return [&flag, frame, afterRender](const std::string& path, ImageFormat format, const Framebuffer& fb, const RenderSettings& s,
                                     const FrameMetadata& meta, int threads, RowProgress* rows) {
    if (meta.frame == frame) {
      if (afterRender && rows) rows->waitFor(fb.height);  // its render is over
      flag = true;
    }
    writeImage(path, format, fb, s, meta, threads, rows);
  };
}

}  // namespace

TEST(Sequence, PlanHasEveryPathAndFolderBeforeAnythingRenders) {
  Fixture fx;
  SequenceRequest r;
  r.frames = {3, 1};
  r.pattern = (fx.dir.path / "a" / "f_####.exr").string();
  r.formatList = "exr,png";
  r.statsFile = (fx.dir.path / "st" / "s.json").string();
  const SequencePlan p = planSequence(r);
  ASSERT_EQ(p.frames.size(), 2u);
  EXPECT_EQ(p.frames[0].frame, 3);
  EXPECT_EQ(p.frames[0].paths, (std::vector<std::string>{(fx.dir.path / "a/f_0003.exr").string(), (fx.dir.path / "a/f_0003.png").string()}));
  EXPECT_EQ(p.folders.size(), 2u);
  EXPECT_EQ(fx.files(), 0u);  // planning touches nothing
  r.pattern = (fx.dir.path / "f.png").string();
  EXPECT_THROW(planSequence(r), UsageError);  // no '#' for two frames
  r.patternLoc = {"s.yaml", 6, 9};
  EXPECT_THROW(planSequence(r), SceneError);  // the scene's own output: told where it is
}

TEST(Sequence, AChunkPlansOnlyItsFrames) {
  Fixture fx;
  SequenceRequest r;
  r.frames = {1, 2, 3, 4, 5};
  r.pattern = (fx.dir.path / "f_####.png").string();
  r.chunk = FrameChunk{2, 1, 0};  // the second task of a 0-based array: frames 3 and 4
  const SequencePlan p = planSequence(r);
  ASSERT_EQ(p.frames.size(), 2u);
  EXPECT_EQ(p.frames[0].frame, 3);
  EXPECT_EQ(p.frames[1].frame, 4);
  r.chunk = FrameChunk{2, 3, 0};  // past the end
  EXPECT_THROW(planSequence(r), UsageError);
}

TEST(Sequence, RendersEveryFrameInOrder) {
  Fixture fx;
  Recorder rec;
  const SequenceResult r = runSequence(fx.plan(), fx.scene, fx.renderer, rec);
  EXPECT_EQ(r.exitCode, kExitOk);
  EXPECT_EQ(rec.events, (std::vector<std::string>{"frame 1 rendered", "frame 2 rendered", "frame 3 rendered", "frame 4 rendered", "ended 0"}));
  EXPECT_EQ(fx.files(), 4u);
  EXPECT_TRUE(r.why.empty());
}

TEST(Sequence, SkipExistingSkipsWholeFramesOnly) {
  Fixture fx;
  Recorder first;
  runSequence(fx.plan(), fx.scene, fx.renderer, first);
  fs::remove(fx.frame(3));
  const std::string before = test::bytesOf(fx.frame(2));
  const DryRun dry = dryRun(fx.plan(ExistingFiles::Skip), fx.scene);
  EXPECT_EQ(dry.skip, 3);
  EXPECT_EQ(dry.render, 1);
  EXPECT_EQ(dry.exitCode, kExitOk);
  Recorder rec;
  const SequenceResult r = runSequence(fx.plan(ExistingFiles::Skip), fx.scene, fx.renderer, rec);
  EXPECT_EQ(r.exitCode, kExitOk);
  EXPECT_EQ(rec.events, (std::vector<std::string>{"frame 1 skipped", "frame 2 skipped", "frame 3 rendered", "frame 4 skipped", "ended 0"}));
  EXPECT_EQ(test::bytesOf(fx.frame(2)), before);
  EXPECT_TRUE(fs::exists(fx.frame(3)));
}

TEST(Sequence, NoOverwriteRefusesAFrameThereAndWritesTheOthers) {
  Fixture fx;
  { std::ofstream(fx.frame(2)) << "mine"; }
  const DryRun dry = dryRun(fx.plan(ExistingFiles::Refuse), fx.scene);
  EXPECT_EQ(dry.refuse, 1);
  EXPECT_EQ(dry.exitCode, kExitFrameFailed);
  Recorder rec;
  const SequenceResult r = runSequence(fx.plan(ExistingFiles::Refuse), fx.scene, fx.renderer, rec);
  EXPECT_EQ(r.exitCode, kExitFrameFailed);
  EXPECT_EQ(rec.events[1], "frame 2 failed");
  EXPECT_EQ(test::bytesOf(fx.frame(2)), "mine");  // nothing the user had is lost
  EXPECT_EQ(fx.files(), 4u);
  EXPECT_NE(r.why.find("1 of 4 frames failed"), std::string::npos) << r.why;
}

// A frame with one of its two files there is refused whole: the dry run says so for
// both files, and the message names the one that is there.
TEST(Sequence, NoOverwriteRefusesTheWholeFrameAndNamesTheFileThere) {
  Fixture fx;
  SequenceRequest r;
  r.frames = {1};
  r.pattern = (fx.dir.path / "f_####.exr").string();
  r.formatList = "exr,png";
  r.existing = ExistingFiles::Refuse;
  const SequencePlan plan = planSequence(r);
  checkFolders(plan, true);
  { std::ofstream(plan.frames[0].paths[1]) << "mine"; }  // the PNG
  const DryRun dry = dryRun(plan, fx.scene);
  ASSERT_EQ(dry.files.size(), 2u);
  EXPECT_EQ(dry.files[0].action, FileAction::Refuse);
  EXPECT_EQ(dry.files[1].action, FileAction::Refuse);
  Recorder rec;
  const SequenceResult result = runSequence(plan, fx.scene, fx.renderer, rec);
  ASSERT_EQ(result.records.size(), 1u);
  EXPECT_NE(result.records[0].error.find("f_0001.png' exists"), std::string::npos) << result.records[0].error;
  EXPECT_FALSE(fs::exists(plan.frames[0].paths[0]));
}

// What a retry can do decides the code: a full disk stops the run (75), a permission
// problem is bad input (2), another error is permanent (1) and the other frames go on.
TEST(Sequence, FailedWritesAreToldApart) {
  struct Case {
    int error, exitCode;
    size_t framesOnDisk;
  };
  for (const Case c : {Case{ENOSPC, kExitRetry, 1}, Case{EIO, kExitRetry, 1}, Case{EACCES, kExitUsage, 3}, Case{EINVAL, kExitFrameFailed, 3}}) {
    Fixture fx;
    Recorder rec;
    const SequenceResult r = runSequence(fx.plan(), fx.scene, fx.renderer, rec, {}, failingAt(2, c.error));
    EXPECT_EQ(r.exitCode, c.exitCode) << std::strerror(c.error);
    EXPECT_EQ(r.failed, 1) << std::strerror(c.error);
    // After a retryable failure no later frame starts; the one rendering meanwhile (3) may
    // still be written, so count only what must be there, and no temporary.
    size_t onDisk = 0;
    for (const auto& e : fs::directory_iterator(fx.dir.path)) {
      EXPECT_EQ(e.path().filename().string()[0], 'f') << e.path();
      ++onDisk;
    }
    if (c.exitCode == kExitRetry) {
      EXPECT_LE(onDisk, 2u);
      EXPECT_FALSE(fs::exists(fx.frame(4)));
    } else {
      EXPECT_EQ(onDisk, c.framesOnDisk) << std::strerror(c.error);
    }
    EXPECT_FALSE(fs::exists(fx.frame(2)));
  }
}

// Mixed failures: the one a retry won't fix wins.
TEST(Sequence, APermanentFailureOutranksARetryableOne) {
  Fixture fx;
  Recorder rec;
  FrameFileWriter writer = [](const std::string& path, ImageFormat format, const Framebuffer& fb, const RenderSettings& s,
                              const FrameMetadata& meta, int threads, RowProgress* rows) {
    if (rows) rows->waitFor(fb.height);
    if (meta.frame == 1) throw IoError("cannot write: bad", EINVAL);
    if (meta.frame == 2) throw IoError("cannot write: full", ENOSPC);
    writeImage(path, format, fb, s, meta, threads, rows);
  };
  const SequenceResult r = runSequence(fx.plan(), fx.scene, fx.renderer, rec, {}, writer);
  EXPECT_EQ(r.exitCode, kExitFrameFailed);
}

// The ranks: 2 over 78 over 1 (frame 1's failure lets the run go on to frame 2's).
TEST(Sequence, FailuresRankBadInputThenTooSmallThenPermanent) {
  struct Case {
    int first, second, exitCode;  // errno of frames 1 and 2's writes; 0: too small
  };
  for (const Case c : {Case{EINVAL, 0, kExitResourcesTooSmall}, Case{EACCES, 0, kExitUsage}}) {
    Fixture fx;
    Recorder rec;
    FrameFileWriter writer = [c](const std::string& path, ImageFormat format, const Framebuffer& fb, const RenderSettings& s,
                                 const FrameMetadata& meta, int threads, RowProgress* rows) {
      if (rows) rows->waitFor(fb.height);
      const int error = meta.frame == 1 ? c.first : meta.frame == 2 ? c.second : -1;
      if (error == 0) throw ResourcesTooSmall("the task's resources are too small: test");
      if (error > 0) throw IoError("cannot write", error);
      writeImage(path, format, fb, s, meta, threads, rows);
    };
    const SequenceResult r = runSequence(fx.plan(), fx.scene, fx.renderer, rec, {}, writer);
    EXPECT_EQ(r.exitCode, c.exitCode) << std::strerror(c.first);
    EXPECT_EQ(r.failed, 2);
    EXPECT_NE(r.why.find("exit " + std::to_string(c.exitCode)), std::string::npos) << r.why;
  }
}

// The stats file names each failure and each frame rendered again, and the task; it
// reads back as the job report reads it.
TEST(Sequence, StatsFileTellsFailuresAndReadsBack) {
  Fixture fx;
  Recorder rec;
  const std::string stats = (fx.dir.path / "stats" / "t.json").string();
  fs::create_directories(fx.dir.path / "stats");
  const SequenceResult r = runSequence(fx.plan(ExistingFiles::Overwrite, stats), fx.scene, fx.renderer, rec, {}, failingAt(3, EINVAL));
  EXPECT_EQ(r.exitCode, kExitFrameFailed);
  const std::string text = test::bytesOf(stats);
  EXPECT_NE(text.find("\"task\": {\"index\": null, \"attempt\": "), std::string::npos) << text;
  std::vector<std::string> skipped;
  { std::ofstream(fx.dir.path / "stats" / "junk.json") << "{not json"; }
  const std::vector<StatsFileContents> read = readStatsFolder((fx.dir.path / "stats").string(), skipped);
  ASSERT_EQ(read.size(), 1u);
  EXPECT_EQ(skipped.size(), 1u);
  ASSERT_EQ(read[0].frames.size(), 4u);
  EXPECT_EQ(read[0].frames[2].frame, 3);
  EXPECT_EQ(read[0].frames[2].status, "failed");
  EXPECT_NE(read[0].frames[2].error.find(std::strerror(EINVAL)), std::string::npos) << read[0].frames[2].error;
  EXPECT_EQ(read[0].frames[0].status, "rendered");
  EXPECT_GT(read[0].frames[0].seconds, 0);
  EXPECT_EQ(read[0].exitCode, kExitFrameFailed);
}

// A stop during a frame's render: the frame is discarded, those before it kept.
TEST(Sequence, StopDuringARenderDiscardsThatFrame) {
  // Frames long enough (hundreds of tiles) that the stop, asked as frame 3's render
  // starts, is seen in the middle of it.
  std::string slow = kScene;
  const std::string fast = "resolution: [32, 16], samples: 1";
  slow.replace(slow.find(fast), fast.size(), "resolution: [512, 256], samples: 32");
  Fixture fx(slow);
  std::atomic<bool> stop{false};
  StopRequests requests;
  requests.stop = &stop;
  requests.stopExitCode = [] { return kExitInterrupted; };
  // The writer starts with the render: frame 3's asks to stop before any row is final.
  const FrameFileWriter writer = raisingAt(stop, 3);
  Recorder rec;
  const SequenceResult r = runSequence(fx.plan(), fx.scene, fx.renderer, rec, requests, writer);
  EXPECT_EQ(r.exitCode, kExitInterrupted);
  EXPECT_TRUE(r.stopped);
  EXPECT_TRUE(fs::exists(fx.frame(1)));
  EXPECT_TRUE(fs::exists(fx.frame(2)));
  EXPECT_FALSE(fs::exists(fx.frame(3)));
  EXPECT_FALSE(fs::exists(fx.frame(4)));
  EXPECT_EQ(rec.events.back(), "ended 130");
  for (const auto& e : fs::directory_iterator(fx.dir.path)) EXPECT_EQ(e.path().filename().string()[0], 'f') << "no temporary";
  EXPECT_NE(r.why.find("stopped by"), std::string::npos);
}

// A stop while a frame is being written (its render done): the write is finished and
// the frame kept; nothing after it starts.
TEST(Sequence, StopDuringAWriteKeepsThatFrame) {
  Fixture fx;
  std::atomic<bool> stop{false};
  StopRequests requests;
  requests.stop = &stop;
  const FrameFileWriter writer = raisingAt(stop, 2, true);
  Recorder rec;
  const SequenceResult r = runSequence(fx.plan(), fx.scene, fx.renderer, rec, requests, writer);
  EXPECT_EQ(r.exitCode, kExitTerminated);  // no stopExitCode given: SIGTERM's
  EXPECT_TRUE(fs::exists(fx.frame(2)));
  EXPECT_FALSE(fs::exists(fx.frame(4)));
  EXPECT_EQ(rec.events[1], "frame 2 rendered");
}

// SIGUSR1's request: finish the frame in progress, then stop with 75.
TEST(Sequence, FinishRequestStopsAfterTheFrameWithRetry) {
  Fixture fx;
  std::atomic<bool> finish{false};
  StopRequests requests;
  requests.finish = &finish;
  const FrameFileWriter writer = raisingAt(finish, 1);
  Recorder rec;
  const SequenceResult r = runSequence(fx.plan(), fx.scene, fx.renderer, rec, requests, writer);
  EXPECT_EQ(r.exitCode, kExitRetry);
  EXPECT_TRUE(r.requeued);
  EXPECT_TRUE(fs::exists(fx.frame(1)));
  EXPECT_FALSE(fs::exists(fx.frame(3)));
}

TEST(Sequence, StatsFileHasEveryFrameAndTheExitCode) {
  Fixture fx;
  Recorder rec;
  const std::string stats = (fx.dir.path / "stats.json").string();
  const SequenceResult r = runSequence(fx.plan(ExistingFiles::Overwrite, stats), fx.scene, fx.renderer, rec);
  EXPECT_EQ(r.exitCode, kExitOk);
  const std::string text = test::bytesOf(stats);
  EXPECT_NE(text.find("\"exit_code\": 0"), std::string::npos) << text;
  EXPECT_NE(text.find("{\"frame\": 4, \"status\": \"rendered\""), std::string::npos) << text;
}
