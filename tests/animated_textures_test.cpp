// Animated textures: a texture's (or the environment's) file name with a frame token
// ('#' run, %04d) reads the file of number frame + frame_offset. Each frame shows its
// own file; a Renderer gives any frame the same bits whatever it rendered before; still
// textures are read once; a frame's files are that frame's identity (frameContentHash);
// a missing frame's file is a SceneError at the texture's key before any frame, and a
// file gone while a run renders fails that frame only (RenderError).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "test_support.h"

#include "spindle/error.h"
#include "spindle/scene/scene_assets.h"
#include "spindle/scene/scene_loader.h"
#include "spindle/sequence/scene_check.h"
#include "spindle/trace/renderer.h"

using namespace spindle;
using spindle::test::sameBits;
using spindle::test::TempDir;

namespace {

/// An 8 x 8 grey image (PGM) of one code value.
void writeGrey(const std::filesystem::path& path, int value) {
  std::ofstream out(path, std::ios::binary);
  out << "P5\n8 8\n255\n" << std::string(64, static_cast<char>(value));
}

/// A float RGB image (PFM) of one value, 16 x 8: an environment map.
void writeConstantPfm(const std::filesystem::path& path, float value) {
  std::ofstream out(path, std::ios::binary);
  out << "PF\n16 8\n-1.0\n";
  for (int i = 0; i < 3 * 16 * 8; ++i) out.write(reinterpret_cast<const char*>(&value), 4);
}

float srgbDecode(int code) {
  const float c = static_cast<float>(code) / 255.0f;
  return c <= 0.04045f ? c / 12.92f : std::pow((c + 0.055f) / 1.055f, 2.4f);
}

/// A ground seen from above, its base_color the texture `floor`, a second material's
/// roughness the still texture `still.pgm` (on a small cylinder off to the side).
std::string groundScene(const std::string& dir, const std::string& floor, const std::string& extra = "") {
  return "render: {resolution: [8, 8], samples: 1, passes: [albedo]}\nframes: 1-3\n"
         "camera: {position: [0, 0, 2], look_at: [0, 0.001, 0], fov: 10}\n"
         "lights: [{type: directional, direction: [0, 0, -1], intensity: 2}]\n"
         "materials: {floor: {base_color: {texture: " + dir + "/" + floor + "}}, "
         "pot: {specular_roughness: {texture: " + dir + "/still.pgm}}}\n"
         "shapes: {can: {profile: [[0.1, 0], [0.1, 0.2]]}}\n"
         "objects: [{name: can, shape: can, material: pot, translation: [5, 5, 0]}]\n"
         "ground: {height: 0, material: floor}\n" + extra;
}

float albedoCentre(const Framebuffer& fb) { return fb.pass(Pass::Albedo)[3 * (4 * 8 + 4)]; }

}  // namespace

// Frame N shows file N + frame_offset; the loader takes frame_offset only with a token.
TEST(AnimatedTextures, EachFrameShowsItsFileAndFrameOffsetShiftsIt) {
  TempDir dir;
  const int codes[] = {0, 40, 120, 200, 250};  // file k's value, k = 1..4
  for (int k = 1; k <= 4; ++k) writeGrey(dir.path / ("tex_" + std::to_string(k) + ".pgm"), codes[k]);
  writeGrey(dir.path / "still.pgm", 128);
  for (const char* pattern : {"tex_#.pgm", "tex_%d.pgm"}) {
    const SceneDesc scene = loadSceneFromString(groundScene(dir.path.string(), pattern), "a.yaml");
    ASSERT_TRUE(scene.materials[0].textures[0].texture.animated);
    EXPECT_FALSE(scene.materials[1].textures[0].texture.animated);
    Renderer renderer(scene, RenderOptions{});
    for (int f = 1; f <= 3; ++f) EXPECT_NEAR(albedoCentre(renderer.render(f)), srgbDecode(codes[f]), 1e-3) << pattern << " frame " << f;
  }
  const SceneDesc shifted = loadSceneFromString(groundScene(dir.path.string(), "tex_#.pgm, frame_offset: 1"), "b.yaml");
  EXPECT_EQ(shifted.materials[0].textures[0].texture.frameOffset, 1);
  Renderer renderer(shifted, RenderOptions{});
  EXPECT_NEAR(albedoCentre(renderer.render(3)), srgbDecode(codes[4]), 1e-3);
  // Three frames: each animated file once (the still texture once in all).
  renderer.render(1), renderer.render(2);
  EXPECT_EQ(renderer.assetStats().textures, 1 + 3);

  auto error = [&](const std::string& floor) {
    try {
      loadSceneFromString(groundScene(dir.path.string(), floor), "bad.yaml");
    } catch (const SceneError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string noToken = error("tex_1.pgm, frame_offset: 2");
  EXPECT_EQ(noToken.rfind("bad.yaml:5:", 0), 0u) << noToken;
  EXPECT_NE(noToken.find("has no frame token"), std::string::npos) << noToken;
  EXPECT_NE(error("tex_#_%02d.pgm").find("mixes '#' and %d"), std::string::npos);
  EXPECT_NE(error("tex_#.pgm, frame_offset: 1.5").find("frame_offset"), std::string::npos);
}

// A frame is a pure function of the scene and its number: one Renderer, frames in any
// order, gives each the bits a fresh Renderer gives it.
TEST(AnimatedTextures, AnyOrderOfFramesGivesTheSameBits) {
  TempDir dir;
  for (int k = 1; k <= 3; ++k) writeGrey(dir.path / ("tex_" + std::to_string(k) + ".pgm"), 50 * k);
  writeGrey(dir.path / "still.pgm", 128);
  const SceneDesc scene = loadSceneFromString(groundScene(dir.path.string(), "tex_#.pgm"), "a.yaml");
  Renderer sequence(scene, RenderOptions{});
  std::vector<Framebuffer> inOrder;
  for (int f : {3, 1, 2, 2}) inOrder.push_back(sequence.render(f));
  for (size_t i = 0; i < inOrder.size(); ++i) {
    const int f = std::vector<int>{3, 1, 2, 2}[i];
    const Framebuffer fresh = Renderer(scene, RenderOptions{}).render(f);
    EXPECT_GT(fresh.rgba[0], 0.0f);
    EXPECT_TRUE(sameBits(inOrder[i].rgba, fresh.rgba)) << "frame " << f;
    EXPECT_TRUE(sameBits(inOrder[i].pass(Pass::Albedo), fresh.pass(Pass::Albedo))) << "frame " << f;
  }
}

// The frame's files are its identity; the scene's hash holds the still ones only (an
// animated file is not read when the scene loads).
TEST(AnimatedTextures, AFramesFilesAreItsIdentity) {
  TempDir dir;
  for (int k = 1; k <= 3; ++k) writeGrey(dir.path / ("tex_" + std::to_string(k) + ".pgm"), 50 * k);
  writeGrey(dir.path / "still.pgm", 128);
  const std::string yaml = groundScene(dir.path.string(), "tex_#.pgm");
  SceneDesc scene = loadSceneFromString(yaml, "a.yaml");
  hashSceneAssets(scene);
  const std::uint64_t h1 = frameContentHash(scene, 1), h2 = frameContentHash(scene, 2), h3 = frameContentHash(scene, 3);
  EXPECT_NE(h1, h2);
  EXPECT_NE(h2, h3);
  writeGrey(dir.path / "tex_2.pgm", 51);
  EXPECT_EQ(frameContentHash(scene, 1), h1);
  EXPECT_NE(frameContentHash(scene, 2), h2);
  EXPECT_EQ(frameContentHash(scene, 3), h3);
  // A still texture changed: every frame.
  writeGrey(dir.path / "still.pgm", 129);
  SceneDesc again = loadSceneFromString(yaml, "a.yaml");
  hashSceneAssets(again);
  EXPECT_NE(frameContentHash(again, 1), h1);
  // Loading reads no animated file: frame 4's is missing, and only frame 4 says so.
  std::filesystem::remove(dir.path / "tex_3.pgm");
  SceneDesc gap = loadSceneFromString(yaml, "a.yaml");
  EXPECT_NO_THROW(hashSceneAssets(gap));
  EXPECT_NO_THROW(frameContentHash(gap, 2));
  EXPECT_THROW(frameContentHash(gap, 3), SceneError);
}

// A frame's missing file: an error at the texture's key naming the frame, before any
// frame renders (render's check) and at validate (which reads every frame's file).
TEST(AnimatedTextures, AMissingFramesFileIsASceneErrorBeforeAnyFrame) {
  TempDir dir;
  writeGrey(dir.path / "tex_1.pgm", 10), writeGrey(dir.path / "tex_3.pgm", 30), writeGrey(dir.path / "still.pgm", 128);
  std::filesystem::create_directory(dir.path / "tex_2.pgm");
  SceneDesc scene = loadSceneFromString(groundScene(dir.path.string(), "tex_#.pgm"), "a.yaml");
  hashSceneAssets(scene);
  EXPECT_NO_THROW(checkAnimatedAssets(scene, {1, 3}));
  try {
    checkAnimatedAssets(scene, {1, 2, 3});
    FAIL() << "no error";
  } catch (const SceneError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind("a.yaml:5:", 0), 0u) << m;
    EXPECT_NE(m.find("frame 2 reads '" + (dir.path / "tex_2.pgm").string() + "', which is a folder"), std::string::npos) << m;
  }
  std::filesystem::remove(dir.path / "tex_2.pgm");
  EXPECT_THROW(checkAnimatedAssets(scene, {2}), SceneError);
  EXPECT_THROW(checkSceneImages(scene, {1, 2, 3}), SceneError);
  EXPECT_NO_THROW(checkSceneImages(scene, {1, 3}));
  // One channel where a normal map needs three, in frame 3 only: its header says so.
  writeGrey(dir.path / "n_1.pgm", 128);
  SceneDesc normals = loadSceneFromString(groundScene(dir.path.string(), "tex_1.pgm", "") , "n.yaml");
  normals.materials[0].normalMap = normals.materials[0].textures[0].texture;
  normals.materials[0].normalMap->path = (dir.path / "n_#.pgm").string(), normals.materials[0].normalMap->animated = true;
  try {
    checkAnimatedAssets(normals, {1});
    FAIL() << "no error";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("a normal map needs 3"), std::string::npos) << e.what();
  }
}

// A file gone between frames (after the run's checks): that frame fails, as a
// RenderError; the file back, the frame renders with the bits of a fresh Renderer.
TEST(AnimatedTextures, AFileGoneWhileRenderingFailsThatFrameOnly) {
  TempDir dir;
  for (int k = 1; k <= 3; ++k) writeGrey(dir.path / ("tex_" + std::to_string(k) + ".pgm"), 50 * k);
  writeGrey(dir.path / "still.pgm", 128);
  const SceneDesc scene = loadSceneFromString(groundScene(dir.path.string(), "tex_#.pgm"), "a.yaml");
  Renderer renderer(scene, RenderOptions{});
  renderer.render(1);
  std::filesystem::rename(dir.path / "tex_2.pgm", dir.path / "away.pgm");
  try {
    renderer.render(2);
    FAIL() << "no error";
  } catch (const RenderError& e) {
    EXPECT_NE(std::string(e.what()).find("tex_2.pgm"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("frame 2"), std::string::npos) << e.what();
  }
  EXPECT_NEAR(albedoCentre(renderer.render(3)), srgbDecode(150), 1e-3);
  std::filesystem::rename(dir.path / "away.pgm", dir.path / "tex_2.pgm");
  EXPECT_TRUE(sameBits(renderer.render(2).rgba, Renderer(scene, RenderOptions{}).render(2).rgba));
}

// An animated environment: each frame lit by its own map (a constant map under `path`
// is a background of its value: the sky seen straight up).
TEST(AnimatedTextures, TheEnvironmentFollowsTheFrame) {
  TempDir dir;
  writeConstantPfm(dir.path / "sky.0001.pfm", 0.25f), writeConstantPfm(dir.path / "sky.0002.pfm", 0.5f);
  const SceneDesc scene = loadSceneFromString(
      "render: {resolution: [8, 8], samples: 1}\nframes: 1-2\n"
      "camera: {position: [0, 0, 1], look_at: [0, 0.001, 2], fov: 10}\n"
      "environment: {file: " + (dir.path / "sky.%04d.pfm").string() + "}\n",
      "env.yaml");
  EXPECT_TRUE(scene.environment.animated);
  Renderer renderer(scene, RenderOptions{});
  EXPECT_NEAR(renderer.render(2).rgba[0], 0.5f, 1e-4);
  EXPECT_NEAR(renderer.render(1).rgba[0], 0.25f, 1e-4);
  EXPECT_THROW(checkAnimatedAssets(scene, {3}), SceneError);
}
