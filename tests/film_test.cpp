// The film (renderer/trace/film.h): the passes it writes, each by its rule in the passes
// table (spindle/scene/passes.h), checked on renders whose answer is known.
#include <algorithm>
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "test_support.h"

#include "sequence/frame_metadata.h"
#include "spindle/scene/scene_loader.h"
#include "spindle/trace/renderer.h"

using namespace spindle;
using spindle::test::kAnimatedTorus;
using spindle::test::renderOne;
using spindle::test::sphereShape;

// The passes the scene asks for are filled: depth, normal, albedo, id.
TEST(RenderPasses, AovsAreFilled) {
  std::string yaml = kAnimatedTorus;
  yaml.replace(yaml.find("seed: 7}"), 8, "seed: 7, passes: [depth, normal, albedo, id]}");
  yaml.erase(yaml.find("ground: {height: 0, material: clay}\n"), 36);
  const Framebuffer fb = renderOne(yaml, 1);
  ASSERT_EQ(fb.pass(Pass::Depth).size(), fb.pixelCount());
  ASSERT_EQ(fb.pass(Pass::Normal).size(), 3 * fb.pixelCount());
  ASSERT_EQ(fb.pass(Pass::Albedo).size(), 3 * fb.pixelCount());
  ASSERT_EQ(fb.pass(Pass::Id).size(), fb.pixelCount());
  // The image centre looks at the torus (id 1); the corner at the sky (depth inf, id 0).
  const size_t centre = static_cast<size_t>(fb.height / 2 * fb.width + fb.width / 2);
  EXPECT_EQ(fb.pass(Pass::Id)[centre], 1.0f);
  EXPECT_GT(fb.pass(Pass::Depth)[centre], 5.0f);
  EXPECT_LT(fb.pass(Pass::Depth)[centre], 20.0f);
  EXPECT_TRUE(std::isinf(fb.pass(Pass::Depth)[0]));
  EXPECT_EQ(fb.pass(Pass::Id)[0], 0.0f);
  EXPECT_EQ(fb.rgba[3], 1.0f);  // the film is opaque by default, the sky too
  EXPECT_NEAR(fb.pass(Pass::Albedo)[3 * centre], 0.8f, 1e-6);
}

// The motion pass: a ball sliding right and up moves on screen by the difference of its
// centre's projections at this frame and the next (pixels, +v up); the sky and a ball
// that holds still have none.
TEST(RenderPasses, MotionIsTheScreenSpaceMotionToTheNextFrame) {
  const std::string yaml = R"(render: {resolution: [200, 100], samples: 4, passes: [motion, id]}
camera: {position: [0, -10, 0], look_at: [0, 0, 0], fov: 40}
shapes: {ball: {profile: [[0, -0.5], [0.35, -0.35], [0.5, 0], [0.35, 0.35], [0, 0.5]], segments: 24}}
objects:
  - {name: slides, shape: ball, translation: {keys: [{frame: 1, value: [-1, 0, 0]}, {frame: 2, value: [-0.8, 0, 0.1]}]}}
  - {name: still, shape: ball, translation: [2, 0, 0]}
)";
  const SceneDesc scene = loadSceneFromString(yaml, "motion.yaml");
  const Framebuffer fb = Renderer(scene, RenderOptions{}).render(1);
  ASSERT_EQ(fb.pass(Pass::Motion).size(), 2 * fb.pixelCount());
  const FrameMetadata now = frameMetadata(scene, 1), next = frameMetadata(scene, 2);
  auto pixel = [](const FrameMetadata& m, const glm::dvec3& p) {
    double r[4];
    for (int j = 0; j < 4; ++j) r[j] = p.x * m.worldToNDC[j] + p.y * m.worldToNDC[4 + j] + p.z * m.worldToNDC[8 + j] + m.worldToNDC[12 + j];
    return glm::dvec2(r[0] / r[3] * 200, r[1] / r[3] * 100);
  };
  // The ball's nearest point to the camera, at its centre's pixel.
  const glm::dvec2 a = pixel(now, {-1, -0.5, 0}), b = pixel(next, {-0.8, -0.5, 0.1});
  const size_t centre = static_cast<size_t>(std::floor(a.y)) * 200 + static_cast<size_t>(std::floor(a.x));
  ASSERT_EQ(fb.pass(Pass::Id)[centre], 1);
  EXPECT_NEAR(fb.pass(Pass::Motion)[2 * centre], b.x - a.x, 0.02 * std::abs(b.x - a.x));
  EXPECT_NEAR(fb.pass(Pass::Motion)[2 * centre + 1], a.y - b.y, 0.02 * std::abs(a.y - b.y));
  EXPECT_GT(fb.pass(Pass::Motion)[2 * centre], 1) << "+u is to the right";
  EXPECT_GT(fb.pass(Pass::Motion)[2 * centre + 1], 0.5) << "+v is up";
  for (size_t p = 0; p < fb.pixelCount(); ++p)
    if (fb.pass(Pass::Id)[p] != 1) {
      EXPECT_EQ(fb.pass(Pass::Motion)[2 * p], 0) << "pixel " << p;
      EXPECT_EQ(fb.pass(Pass::Motion)[2 * p + 1], 0) << "pixel " << p;
    }
}

// The vectors pass, checked by finite differences as a compositor would: a ball on a
// three-key path, seen by a camera that moves too, at the middle key (vectors both ways),
// at the last key (forward 0: the track holds; backward the way it came) and at a handle
// frame past the keys (both 0); each against its centre's projections through the
// worldToNDC of consecutive frames' headers.
TEST(RenderPasses, VectorsAreTheMotionToTheNextAndPreviousFrames) {
  const std::string yaml = R"(render: {resolution: [200, 100], samples: 4, passes: [vectors, motion, id]}
camera: {position: {keys: [{frame: 1, value: [0, -10, 0]}, {frame: 3, value: [0.4, -10, 0.2]}]}, look_at: [0, 0, 0], fov: 40}
shapes: {ball: {profile: [[0, -0.5], [0.35, -0.35], [0.5, 0], [0.35, 0.35], [0, 0.5]], segments: 24}}
objects:
  - name: slides
    shape: ball
    translation: {keys: [{frame: 1, value: [-1.2, 0, 0]}, {frame: 2, value: [-0.8, 0, 0.2]}, {frame: 3, value: [-0.2, 0, 0.3]}]}
)";
  const SceneDesc scene = loadSceneFromString(yaml, "vectors.yaml");
  Renderer renderer(scene, RenderOptions{});
  auto pixel = [](const FrameMetadata& m, const glm::dvec3& p) {
    double r[4];
    for (int j = 0; j < 4; ++j) r[j] = p.x * m.worldToNDC[j] + p.y * m.worldToNDC[4 + j] + p.z * m.worldToNDC[8 + j] + m.worldToNDC[12 + j];
    return glm::dvec2(r[0] / r[3] * 200, r[1] / r[3] * 100);
  };
  auto centreAt = [](int frame) {  // the ball's nearest point to the camera, by its track (held past the keys)
    const glm::dvec3 keys[] = {{-1.2, -0.5, 0}, {-0.8, -0.5, 0.2}, {-0.2, -0.5, 0.3}};
    return keys[std::clamp(frame, 1, 3) - 1];
  };
  for (int frame : {2, 3, 5}) {
    const Framebuffer fb = renderer.render(frame);
    ASSERT_EQ(fb.pass(Pass::Vectors).size(), 4 * fb.pixelCount());
    const glm::dvec2 now = pixel(frameMetadata(scene, frame), centreAt(frame));
    const glm::dvec2 next = pixel(frameMetadata(scene, frame + 1), centreAt(frame + 1));
    const glm::dvec2 previous = pixel(frameMetadata(scene, frame - 1), centreAt(frame - 1));
    const size_t c = static_cast<size_t>(std::floor(now.y)) * 200 + static_cast<size_t>(std::floor(now.x));
    ASSERT_EQ(fb.pass(Pass::Id)[c], 1) << "frame " << frame;
    const float* v = &fb.pass(Pass::Vectors)[4 * c];
    const glm::dvec2 forward(next.x - now.x, now.y - next.y), backward(previous.x - now.x, now.y - previous.y);
    for (int k = 0; k < 2; ++k) {
      EXPECT_NEAR(v[k], forward[k], 0.03 * std::abs(forward[k]) + 1e-3) << "frame " << frame << " forward " << "uv"[k];
      EXPECT_NEAR(v[2 + k], backward[k], 0.03 * std::abs(backward[k]) + 1e-3) << "frame " << frame << " backward " << "uv"[k];
    }
    EXPECT_EQ(v[0], fb.pass(Pass::Motion)[2 * c]) << "forward is the motion pass";
    EXPECT_EQ(v[1], fb.pass(Pass::Motion)[2 * c + 1]);
    if (frame == 2) {
      EXPECT_GT(v[0], 1);
      EXPECT_LT(v[2], -1);
      EXPECT_GT(v[1], 0.5);
      EXPECT_LT(v[3], -0.5);
    }
    if (frame == 3) {
      EXPECT_EQ(v[0], 0.0f);
      EXPECT_LT(v[2], -1);
    }
    if (frame == 5) {
      EXPECT_EQ(v[0], 0.0f);
      EXPECT_EQ(v[2], 0.0f);
    }
  }
}

// render.film: opaque by default (A = 1, the sky in RGB); transparent, the sky adds
// nothing and A is the coverage, RGB premultiplied by it. The same samples fall in both:
// an opaque pixel is the transparent one over the sky, RGB_t + (1 − A_t) · sky, and
// pixels that see only sky are RGBA 0.
TEST(RenderFilm, OpaqueByDefaultTransparentIsPremultipliedCoverage) {
  const std::string base = "render: {resolution: [80, 60], samples: 8";
  const std::string rest = "}\nbackground: [0.2, 0.4, 0.8]\ncamera: {position: [0, -6, 0], look_at: [0, 0, 0], fov: 30}\n"
                           "lights: [{type: directional, direction: [1, 1, -1], intensity: 2}]\n"
                           "shapes: {sphere: {profile: " + sphereShape(32) + ", segments: 64}}\n"
                           "objects: [{name: ball, shape: sphere}]\n";
  const Framebuffer opaque = renderOne(base + rest, 1), transparent = renderOne(base + ", film: {transparent: true}" + rest, 1);
  const float sky[3] = {0.2f, 0.4f, 0.8f};
  size_t skyOnly = 0, edge = 0, covered = 0;
  for (size_t i = 0; i < opaque.pixelCount(); ++i) {
    ASSERT_EQ(opaque.rgba[4 * i + 3], 1.0f) << "pixel " << i;
    const float a = transparent.rgba[4 * i + 3];
    for (int c = 0; c < 3; ++c)
      ASSERT_NEAR(opaque.rgba[4 * i + c], transparent.rgba[4 * i + c] + (1 - a) * sky[c], 1e-6) << "pixel " << i;
    if (a == 0) {
      ++skyOnly;
      for (int c = 0; c < 3; ++c) ASSERT_EQ(transparent.rgba[4 * i + c], 0.0f);
    }
    edge += a > 0 && a < 1;
    covered += a == 1;
  }
  EXPECT_GT(skyOnly, 2000u);
  EXPECT_GT(covered, 300u);
  EXPECT_GT(edge, 20u) << "partly covered pixels on the silhouette";
}
