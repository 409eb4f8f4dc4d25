// frame_metadata: what a frame's header says, tested as a compositor reads it.
#include <array>
#include <cstdio>

#include <gtest/gtest.h>

#include "sequence/frame_metadata.h"
#include "spindle/scene/scene_loader.h"
#include "spindle/trace/renderer.h"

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
