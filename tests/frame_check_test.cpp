// verifyFrame (frame_check.h) on every kind of file a farm finds where a frame should be:
// whole frames of this scene (EXR and PNG), missing ones, empty ones, files cut at every
// kind of offset, another scene's, another resolution's, another sample count's, a
// frame copied under another frame's name, a PNG named .exr. And --skip-existing,
// which renders again exactly the frames that are not ok (=any: skips any file).
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "spindle/scene/scene_loader.h"
#include "spindle/sequence/frame_check.h"
#include "spindle/sequence/sequence.h"
#include "spindle/trace/renderer.h"
#include "test_support.h"

using namespace spindle;
namespace fs = std::filesystem;

namespace {

const std::string& kScene = test::kAnimatedTorus;

struct NullObserver : SequenceObserver {
  std::vector<FrameRecord> records;
  void frameEnded(const FrameRecord& r) override { records.push_back(r); }
};

struct Frames {
  test::TempDir dir;
  SceneDesc scene = loadSceneFromString(kScene, "s.yaml");

  /// Renders frames 1-3 of `scene` to `ext` files, and returns the plan that wrote them.
  SequencePlan render(const std::string& ext, ExistingFiles existing = ExistingFiles::Overwrite, const SceneDesc* with = nullptr,
                      std::vector<FrameRecord>* records = nullptr) {
    const SceneDesc& s = with ? *with : scene;
    SequenceRequest r;
    r.frames = {1, 2, 3};
    r.pattern = (dir.path / ("f_####." + ext)).string();
    r.existing = existing;
    SequencePlan plan = planSequence(r);
    checkFolders(plan, true);
    Renderer renderer(s, RenderOptions{});
    NullObserver observer;
    runSequence(plan, s, renderer, observer);
    if (records) *records = observer.records;
    return plan;
  }
  FrameVerdict verdict(const SequencePlan& plan, int index, const SceneDesc* with = nullptr) const {
    const PlannedFrame& f = plan.frames[static_cast<size_t>(index)];
    return verifyFrame(with ? *with : scene, f.frame, f.paths, plan.formats);
  }
};

void truncate(const std::string& path, std::uintmax_t size) { fs::resize_file(path, size); }

}  // namespace

TEST(FrameCheck, WholeFramesOfThisSceneAreOk) {
  for (const char* ext : {"exr", "png"}) {
    Frames fx;
    const SequencePlan plan = fx.render(ext);
    for (int i = 0; i < 3; ++i) {
      const FrameVerdict v = fx.verdict(plan, i);
      EXPECT_EQ(v.state, FrameState::Ok) << ext << " frame " << i + 1 << ": " << v.reason();
      EXPECT_TRUE(v.reason().empty());
    }
  }
}

TEST(FrameCheck, AMissingFileIsMissing) {
  Frames fx;
  const SequencePlan plan = fx.render("exr");
  fs::remove(plan.frames[1].paths[0]);
  const FrameVerdict v = fx.verdict(plan, 1);
  EXPECT_EQ(v.state, FrameState::Missing);
  EXPECT_NE(v.reason().find("f_0002.exr': it does not exist"), std::string::npos) << v.reason();
}

// Cut anywhere (inside the magic number, the header, the chunk table, the first chunk,
// the last byte) or emptied: damaged, with the reason.
TEST(FrameCheck, FilesCutAtAnyOffsetAreDamaged) {
  for (const char* ext : {"exr", "png"}) {
    Frames fx;
    const SequencePlan plan = fx.render(ext);
    const std::string path = plan.frames[0].paths[0];
    const std::string whole = test::bytesOf(path);
    const std::uintmax_t size = whole.size();
    for (std::uintmax_t cut : {std::uintmax_t{0}, std::uintmax_t{3}, std::uintmax_t{8}, std::uintmax_t{40}, std::uintmax_t{300},
                               size / 2, size - 13, size - 1}) {
      { std::ofstream(path, std::ios::binary) << whole; }
      truncate(path, cut);
      const FrameVerdict v = fx.verdict(plan, 0);
      EXPECT_EQ(v.state, FrameState::Damaged) << ext << " cut at " << cut << " of " << size << ": " << v.reason();
      EXPECT_FALSE(v.why.empty());
      if (cut == 0) {
        EXPECT_EQ(v.why, "empty (0 bytes)");
      }
    }
  }
}

// A chunk table that points outside the file, or at bytes that are no chunk's leader (a
// bad copy, a sync that mixed two versions): damaged, though every byte is there.
TEST(FrameCheck, AnExrWhoseChunkTableIsWrongIsDamaged) {
  Frames fx;
  const SequencePlan plan = fx.render("exr");
  const std::string path = plan.frames[0].paths[0];
  const std::string whole = test::bytesOf(path);
  // The table follows the header: its first entry is the offset just past it.
  size_t table = 0, chunks = 0;
  for (size_t p = 0; p + 8 <= whole.size() && !chunks; ++p) {
    std::uint64_t v = 0;
    std::memcpy(&v, whole.data() + p, 8);
    for (size_t n = 1; n <= 16; ++n)
      if (v == p + 8 * n) table = p, chunks = n;
  }
  ASSERT_GE(chunks, 2u);
  for (std::uint64_t bad : {std::uint64_t{whole.size() + 100}, std::uint64_t{table + 8 * chunks + 3}}) {
    std::string bytes = whole;
    std::memcpy(bytes.data() + table + 8 * (chunks - 1), &bad, 8);  // the last chunk's entry
    { std::ofstream(path, std::ios::binary) << bytes; }
    const FrameVerdict v = fx.verdict(plan, 0);
    EXPECT_EQ(v.state, FrameState::Damaged) << "offset " << bad << ": " << v.reason();
  }
}

TEST(FrameCheck, APngWithACorruptHeaderChunkIsDamaged) {
  Frames fx;
  const SequencePlan plan = fx.render("png");
  const std::string path = plan.frames[0].paths[0];
  std::string bytes = test::bytesOf(path);
  bytes[17] ^= 0x40;  // inside IHDR's width: its CRC no longer matches
  { std::ofstream(path, std::ios::binary) << bytes; }
  const FrameVerdict v = fx.verdict(plan, 0);
  EXPECT_EQ(v.state, FrameState::Damaged);
  EXPECT_NE(v.why.find("IHDR"), std::string::npos) << v.why;
}

TEST(FrameCheck, AnotherFormatUnderTheNameIsDamaged) {
  Frames fx;
  const SequencePlan png = fx.render("png");
  const SequencePlan exr = fx.render("exr");
  fs::copy_file(png.frames[0].paths[0], exr.frames[0].paths[0], fs::copy_options::overwrite_existing);
  const FrameVerdict v = fx.verdict(exr, 0);
  EXPECT_EQ(v.state, FrameState::Damaged);
  EXPECT_NE(v.why.find("not an EXR"), std::string::npos) << v.why;
}

// The scene changed (a light's intensity), the run's samples or resolution differ, or a
// frame was copied under another's name: stale, naming each difference.
TEST(FrameCheck, AnotherScenesOrSettingsFramesAreStale) {
  for (const char* ext : {"exr", "png"}) {
    Frames fx;
    const SequencePlan plan = fx.render(ext);
    SceneDesc changed = loadSceneFromString(std::string(kScene).replace(kScene.find("intensity: 400"), 14, "intensity: 300"), "s.yaml");
    FrameVerdict v = fx.verdict(plan, 0, &changed);
    EXPECT_EQ(v.state, FrameState::Stale) << ext;
    EXPECT_NE(v.why.find("scene hash"), std::string::npos) << v.why;
    EXPECT_NE(v.why.find("the scene file, or an image it reads, changed"), std::string::npos) << v.why;

    SceneDesc samples = fx.scene;
    samples.render.samples = 8;
    v = fx.verdict(plan, 1, &samples);
    EXPECT_EQ(v.state, FrameState::Stale);
    EXPECT_EQ(v.why, "samples 4, this run's 8");

    SceneDesc resolution = fx.scene;
    resolution.render.width = 80;
    v = fx.verdict(plan, 1, &resolution);
    EXPECT_EQ(v.state, FrameState::Stale);
    EXPECT_EQ(v.why, "resolution 96x64, this run's 80x64");

    fs::copy_file(plan.frames[0].paths[0], plan.frames[2].paths[0], fs::copy_options::overwrite_existing);
    v = fx.verdict(plan, 2);
    EXPECT_EQ(v.state, FrameState::Stale);
    EXPECT_NE(v.why.find("frame 1, this run's 3"), std::string::npos) << v.why;
  }
}

// --skip-existing renders again what is not ok (the files replaced whole, the records say
// why) and leaves ok frames untouched; =any skips whatever is there.
TEST(FrameCheck, SkipExistingRendersAgainExactlyTheFramesNotOk) {
  Frames fx;
  const SequencePlan plan = fx.render("exr");
  const std::string ok = test::bytesOf(plan.frames[0].paths[0]);
  const std::string good2 = test::bytesOf(plan.frames[1].paths[0]);
  truncate(plan.frames[1].paths[0], 500);  // damaged
  SceneDesc other = fx.scene;
  other.render.samples = 1;
  { Renderer r(other, RenderOptions{}); NullObserver o; SequencePlan one = plan; one.frames = {plan.frames[2]}; runSequence(one, other, r, o); }
  const std::string stale = test::bytesOf(plan.frames[2].paths[0]);

  std::vector<FrameRecord> any;
  fx.render("exr", ExistingFiles::SkipAny, nullptr, &any);
  ASSERT_EQ(any.size(), 3u);
  for (const FrameRecord& r : any) EXPECT_EQ(r.status, FrameRecord::Status::Skipped);
  EXPECT_EQ(test::bytesOf(plan.frames[2].paths[0]), stale);

  std::vector<FrameRecord> records;
  fx.render("exr", ExistingFiles::Skip, nullptr, &records);
  ASSERT_EQ(records.size(), 3u);
  EXPECT_EQ(records[0].status, FrameRecord::Status::Skipped);
  EXPECT_EQ(records[1].status, FrameRecord::Status::Rendered);
  EXPECT_EQ(records[1].replaced.rfind("damaged: '", 0), 0u) << records[1].replaced;
  EXPECT_EQ(records[2].status, FrameRecord::Status::Rendered);
  EXPECT_EQ(records[2].replaced.rfind("stale: '", 0), 0u) << records[2].replaced;
  EXPECT_NE(records[2].replaced.find("samples 1, this run's 4"), std::string::npos) << records[2].replaced;
  EXPECT_EQ(test::bytesOf(plan.frames[0].paths[0]), ok);
  EXPECT_EQ(test::bytesOf(plan.frames[1].paths[0]), good2);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(fx.verdict(plan, i).state, FrameState::Ok);
  // The dry run agrees beforehand: it skips only what checks ok, and says what it replaces.
  truncate(plan.frames[1].paths[0], 0);
  const DryRun dry = dryRun(plan.existing == ExistingFiles::Skip ? plan : [&] { SequencePlan p = plan; p.existing = ExistingFiles::Skip; return p; }(), fx.scene);
  EXPECT_EQ(dry.skip, 2);
  EXPECT_EQ(dry.render, 1);
  EXPECT_EQ(dry.files[1].action, FileAction::Overwrite);
  EXPECT_EQ(dry.files[1].replaces, "damaged: empty (0 bytes)");
}
