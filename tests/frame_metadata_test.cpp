// frame_metadata: what a frame's header says, tested as a compositor reads it.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "sequence/frame_metadata.h"
#include "spindle/image/image_io.h"
#include "spindle/scene/scene_loader.h"
#include "spindle/sequence/scene_check.h"
#include "spindle/support/atomic_file.h"
#include "spindle/trace/renderer.h"
#include "test_support.h"

using namespace spindle;

// The EXR camera attributes, tested as a compositor uses them: a point projected through
// worldToNDC lands where the renderer drew it, and worldToCamera puts it in front (+z)
// and to the right (+x) where it is.
TEST(CameraAttributes, WorldToNdcProjectsAKnownPointWhereItIsDrawn) {
  const glm::dvec3 point(1.5, 0.8, 2.2);
  char yaml[1024];
  std::snprintf(yaml, sizeof yaml, R"(render: {resolution: [200, 120], samples: 64, film: {transparent: true}}
camera: {position: [7, -9, 5], look_at: [0, 0, 1], up: [0, 0, 1], fov: 38}
shapes: {ball: {profile: [[0, -0.05], [0.035, -0.035], [0.05, 0], [0.035, 0.035], [0, 0.05]], segments: 24}}
objects: [{name: b, shape: ball, translation: [%.17g, %.17g, %.17g]}]
)",
                point.x, point.y, point.z);
  const SceneDesc scene = loadSceneFromString(yaml, "ndc.yaml");
  const Framebuffer fb = Renderer(scene, RenderOptions{}).render(1);
  double sum = 0, sx = 0, sy = 0;
  for (int y = 0; y < fb.height; ++y)
    for (int x = 0; x < fb.width; ++x) {
      const double a = fb.rgba[4 * static_cast<size_t>(y * fb.width + x) + 3];
      sum += a, sx += a * (x + 0.5), sy += a * (y + 0.5);
    }
  ASSERT_GT(sum, 1);
  const FrameMetadata meta = frameMetadata(scene, 1);
  ASSERT_TRUE(meta.hasCamera);
  auto rowTimes = [&](const std::array<float, 16>& m) {  // Imath: p · M, then / w
    double r[4];
    for (int j = 0; j < 4; ++j) r[j] = point.x * m[j] + point.y * m[4 + j] + point.z * m[8 + j] + m[12 + j];
    return glm::dvec4(r[0], r[1], r[2], r[3]);
  };
  const glm::dvec4 ndc = rowTimes(meta.worldToNDC);
  EXPECT_NEAR(ndc.x / ndc.w * fb.width, sx / sum, 0.05);
  EXPECT_NEAR(ndc.y / ndc.w * fb.height, sy / sum, 0.05);
  const glm::dvec4 cam = rowTimes(meta.worldToCamera);
  EXPECT_NEAR(cam.z, glm::dot(point - glm::dvec3(7, -9, 5), glm::normalize(glm::dvec3(-7, 9, -4))), 1e-4) << "depth along the view";
  EXPECT_GT(cam.x, 0) << "right of the image centre";
  EXPECT_EQ(cam.w, 1);
  EXPECT_EQ(meta.shutterOpen, 1);
  EXPECT_EQ(meta.shutterClose, 1);
}

namespace {

const char* kLensScene = R"(fps: %s
render: {resolution: [96, 64], samples: 2, passes: [depth]%s}
camera: {position: [0, -8, 2], look_at: [0, 0, 0.8], fov: 40%s}
lights: [{type: point, position: [3, -4, 5], intensity: 60}]
shapes: {ball: {profile: [[0, 0], [0.5, 0.15], [0.6, 0.6], [0.5, 1.05], [0, 1.2]]}}
objects: [{name: a, shape: ball}]
)";

std::string lensScene(const char* fps, const char* render, const char* lens) {
  char yaml[2048];
  std::snprintf(yaml, sizeof yaml, kLensScene, fps, render, lens);
  return yaml;
}

ImageData writeAndRead(const SceneDesc& scene, const std::string& path) {
  const Framebuffer fb = Renderer(scene, RenderOptions{}).render(1);
  writeAtomically(path, [&](const std::string& tmp) { writeImage(tmp, ImageFormat::Exr, fb, scene.render, frameMetadata(scene, 1)); });
  return readImage(path);
}

}  // namespace

// What a compositor's pipeline reads from a frame's header besides the camera: the
// colour space, the frame rate, the lens (from a 36 mm-wide filmback), the user's own
// attributes; and the depth at the sky as asked.
TEST(FrameAttributes, ColourLensRateAndTheUsersOwn) {
  test::TempDir dir;
  const SceneDesc scene = loadSceneFromString(
      lensScene("23.976", ", depth: {sky: 1e6}, exr: {attributes: {shot: sq010_0040, take: 3, gain: 1.5, quoted: \"42\"}}",
                ", aperture_radius: 0.01, focus_distance: 7.5"),
      "lens.yaml");
  const ImageData img = writeAndRead(scene, (dir.path / "a.exr").string());
  EXPECT_EQ(img.attributes.at("colorInteropID"), "lin_rec709_scene");
  EXPECT_EQ(img.attributes.at("oiio:ColorSpace"), "lin_rec709_scene");
  EXPECT_NE(img.attributes.at("chromaticities").find("0.64"), std::string::npos) << img.attributes.at("chromaticities");
  EXPECT_NE(img.attributes.at("framesPerSecond").find("24000/1001"), std::string::npos) << img.attributes.at("framesPerSecond");
  EXPECT_EQ(img.attributes.at("focus"), "7.5");
  // A 96x64 frame: a 36 x 24 mm filmback; fov 40: focal length 12 / tan 20°; the f-stop
  // of a 2 cm aperture (a scene unit is a metre).
  const double focal = 12 / std::tan(20 * 3.14159265358979 / 180);
  EXPECT_NEAR(std::stod(img.attributes.at("spindle:focalLength")), focal, 1e-4);
  EXPECT_NEAR(std::stod(img.attributes.at("FNumber")), focal / 20, 1e-4);  // OpenEXR's `aperture`, as OpenImageIO names it
  EXPECT_NE(img.attributes.at("spindle:filmback").find("36"), std::string::npos);
  EXPECT_EQ(img.attributes.at("shot"), "sq010_0040");
  EXPECT_EQ(img.attributes.at("take"), "3");
  EXPECT_EQ(img.attributes.at("gain"), "1.5");
  EXPECT_EQ(img.attributes.at("quoted"), "42");
  EXPECT_EQ(img.at(0, 0, img.channel("Z")), 1e6f) << "the sky's depth";
  // A pinhole has no f-stop; 24 fps is 24/1; the sky's depth is +inf by default.
  const SceneDesc pinhole = loadSceneFromString(lensScene("24", "", ""), "pinhole.yaml");
  const ImageData p = writeAndRead(pinhole, (dir.path / "p.exr").string());
  EXPECT_EQ(p.attributes.count("FNumber") + p.attributes.count("aperture"), 0u);
  EXPECT_NE(p.attributes.at("framesPerSecond").find("24/1"), std::string::npos) << p.attributes.at("framesPerSecond");
  EXPECT_TRUE(std::isinf(p.at(0, 0, p.channel("Z"))));
}

TEST(FrameAttributes, BadSettingsAreErrorsAtTheirKey) {
  auto error = [](const char* render) {
    try {
      loadSceneFromString(lensScene("24", render, ""), "bad.yaml");
    } catch (const SceneError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error(", exr: {attributes: {\"spindle:frame\": 3}}").find("Spindle writes itself"), std::string::npos);
  EXPECT_NE(error(", exr: {attributes: {capDate: now}}").find("bad.yaml:2:"), std::string::npos);
  EXPECT_NE(error(", exr: {attributes: {list: [1, 2]}}").find("a string or a number"), std::string::npos);
  EXPECT_NE(error(", exr: {attributes: [shot]}").find("a map"), std::string::npos);
  EXPECT_NE(error(", depth: {sky: -1}").find("depth sky"), std::string::npos);
  EXPECT_NE(error(", depth: {far: 1}").find("far"), std::string::npos);
  EXPECT_EQ(error(", depth: {sky: inf}"), "no error");
  EXPECT_EQ(error(", depth: {sky: infinity}"), "no error");
  EXPECT_NE(error(", exr: {attributes: {aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa: 1}}").find("at most 31"), std::string::npos);
  EXPECT_EQ(error(", exr: {attributes: {aaaaaaaaaaaaaaaaaaaaaaaaaaaaaaa: 1}}"), "no error");
  EXPECT_NE(error(", exr: {attributes: {big: 99999999999}}").find("32-bit int"), std::string::npos);
  EXPECT_NE(error(", exr: {attributes: {gain: .nan}}").find("not a finite number"), std::string::npos);
  std::string twice = lensScene("24", "", "");
  twice.replace(twice.find("passes: [depth]"), 15, "passes: [depth, normal, depth]");
  try {
    loadSceneFromString(twice, "twice.yaml");
    ADD_FAILURE() << "a pass listed twice is taken";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("twice.yaml:2:68: render passes: 'depth' is listed twice"), std::string::npos) << e.what();
  }
  EXPECT_EQ(error(", exr: {attributes: {big: \"99999999999\"}}"), "no error");
}

// A half channel overflows above 65504: an emitter or a sky that bright, written to a
// half EXR, is a warning (the frame is still written); a float EXR or a PNG is not.
TEST(FrameAttributes, HalfOverflowIsAWarning) {
  std::string yaml = lensScene("24", "", "");
  yaml += "materials: {hot: {emission_luminance: 70000}}\n";
  yaml.replace(yaml.find("{name: a, shape: ball}"), 22, "{name: a, shape: ball, material: hot}");
  auto overflow = [](const std::vector<std::string>& w) {
    return std::any_of(w.begin(), w.end(), [](const std::string& s) { return s.find("65504") != std::string::npos; });
  };
  const SceneDesc hot = loadSceneFromString(yaml, "hot.yaml");
  EXPECT_TRUE(overflow(runWarnings(hot, {ImageFormat::Exr}, {1})));
  EXPECT_FALSE(overflow(runWarnings(hot, {ImageFormat::Png}, {1})));
  std::string floats = yaml;
  floats.replace(floats.find("passes: [depth]"), 15, "passes: [depth], exr: {pixel_type: float}");
  EXPECT_FALSE(overflow(runWarnings(loadSceneFromString(floats, "hot.yaml"), {ImageFormat::Exr}, {1})));
  EXPECT_FALSE(overflow(runWarnings(loadSceneFromString(lensScene("24", "", ""), "cool.yaml"), {ImageFormat::Exr}, {1})));
}
