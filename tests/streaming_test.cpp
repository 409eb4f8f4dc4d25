// A frame's writer runs beside its render and encodes rows as they become final
// (RowProgress): the files are the bytes a writer of the finished frame would write, and
// a frame that never finishes leaves no file.
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <thread>

#include <gtest/gtest.h>

#include "spindle/support/atomic_file.h"
#include "spindle/image/image_io.h"
#include "spindle/trace/renderer.h"
#include "spindle/image/row_progress.h"
#include "spindle/scene/scene_loader.h"
#include "test_support.h"

using namespace spindle;
using test::bytesOf;
using test::TempDir;
namespace fs = std::filesystem;

namespace {
SceneDesc seedScene(const std::string& extra) {
  SceneDesc scene = loadSceneFile(std::string(SPINDLE_SOURCE_DIR) + "/scenes/seed_torus.yaml");
  scene.render.width = 200;  // not a multiple of the tile or chunk size
  scene.render.height = 110;
  scene.render.samples = 2;
  if (extra == "passes")
    for (Pass p : {Pass::Depth, Pass::Normal, Pass::Albedo, Pass::Id}) scene.render.passes.add(p);
  if (extra == "piz") scene.render.exrCompression = "piz";
  if (extra == "zips") scene.render.exrCompression = "zips";
  if (extra == "png16") scene.render.pngBitDepth = 16;
  return scene;
}
}  // namespace

// Every writer, started before the render, against the same writer on the finished
// frame: the same bytes, for several tile sizes and thread counts.
class Streaming : public ::testing::TestWithParam<std::string> {};

TEST_P(Streaming, SameBytesAsWritingTheFinishedFrame) {
  const SceneDesc scene = seedScene(GetParam());
  const ImageFormat format = GetParam().rfind("png", 0) == 0 ? ImageFormat::Png : ImageFormat::Exr;
  TempDir dir;
  for (const auto& [tileSize, threadCount] : {std::pair{16, 2}, std::pair{4, 2}, std::pair{64, 1}}) {
    const int tile = tileSize, threads = threadCount;  // clang 14 does not capture structured bindings
    RenderOptions options;
    options.tileSize = tile;
    options.threads = threads;
    Renderer renderer(scene, options);
    const FrameMetadata meta{7, scene.timeOfFrame(7), scene.render.samples, scene.render.seed, scene.contentHash};
    Framebuffer fb = renderer.newFramebuffer();
    RowProgress rows(fb.height);
    const fs::path streamed = dir.path / ("streamed" + std::to_string(tile)), whole = dir.path / ("whole" + std::to_string(tile));
    std::thread writer([&] { writeImage(streamed.string(), format, fb, scene.render, meta, threads, &rows); });
    renderer.renderInto(7, fb, nullptr, nullptr, &rows);
    writer.join();
    EXPECT_EQ(rows.ready(), fb.height);
    writeImage(whole.string(), format, fb, scene.render, meta, threads);
    EXPECT_EQ(bytesOf(streamed), bytesOf(whole)) << "tile " << tile << ", " << threads << " threads";
  }
}

INSTANTIATE_TEST_SUITE_P(Writers, Streaming, ::testing::Values("zip", "passes", "zips", "piz", "png8", "png16"));

// A render stopped before its first tile: the writer waiting on it gives up, and
// writeAtomically leaves nothing in the folder.
TEST(Streaming, StoppedRenderLeavesNoFile) {
  const SceneDesc scene = seedScene("");
  Renderer renderer(scene, {});
  TempDir dir;
  for (const ImageFormat format : {ImageFormat::Exr, ImageFormat::Png}) {
    Framebuffer fb = renderer.newFramebuffer();
    RowProgress rows(fb.height);
    bool abandoned = false;
    std::thread writer([&] {
      try {
        writeAtomically((dir.path / "f").string(), [&](const std::string& tmp) { writeImage(tmp, format, fb, scene.render, {}, 1, &rows); });
      } catch (const FrameAbandoned&) {
        abandoned = true;
      }
    });
    const std::atomic<bool> stop{true};
    EXPECT_THROW(renderer.renderInto(1, fb, nullptr, &stop, &rows), RenderCancelled);
    writer.join();
    EXPECT_TRUE(abandoned);
    EXPECT_TRUE(fs::is_empty(dir.path));
  }
}
