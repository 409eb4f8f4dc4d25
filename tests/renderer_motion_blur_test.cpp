// Motion blur as pictures: the sweep of a turning bar against its closed form, a blurred
// frame against the mean of the instants in its shutter, and the same bits for any
// thread count, tile size and kernel build.
#include <cmath>
#include <cstring>

#include <gtest/gtest.h>

#include "test_support.h"

#include "sequence/frame_metadata.h"
#include "spindle/scene/scene_loader.h"
#include "spindle/trace/renderer.h"

using namespace spindle;
using spindle::test::sameBits;
using spindle::test::sphereShape;

namespace {


/// A rod of half-width w (a thin capped cylinder laid along x) turning `degrees` about z
/// while the shutter is open, seen from high above through a narrow lens: the image is
/// the plane z = 0, 2.6 units across, the pivot at its centre.
std::string turningBar(double w, double degrees, const std::string& interpolation) {
  // Laid along x: 90° about y; then turned about z: q_z(θ) · q_y(90°).
  auto key = [](double frame, double theta) {
    const double cy = std::cos(kPi / 4), sy = std::sin(kPi / 4), cz = std::cos(theta / 2), sz = std::sin(theta / 2);
    char k[256];
    std::snprintf(k, sizeof k, "        - {frame: %g, quaternion: [%.17g, %.17g, %.17g, %.17g]}\n", frame, cz * cy, -sz * sy, cz * sy, sz * cy);
    return std::string(k);
  };
  char buf[1024];
  std::snprintf(buf, sizeof buf, R"(render: {resolution: [256, 256], samples: 256, seed: 3, motion_blur: {shutter: 1, position: start}, film: {transparent: true}}
camera: {position: [0, 0, 100], look_at: [0, 0, 0], up: [0, 1, 0], fov: %.17g}
shapes: {rod: {profile: [[0, -1.25], [%.17g, -1.25], [%.17g, 1.25], [0, 1.25]], segments: 32}}
objects:
  - name: bar
    shape: rod
    rotation:
      interpolation: %s
      keys:
)",
                2 * std::atan(1.3 / 100) * 180 / kPi, w, w, interpolation.c_str());
  return buf + key(1, 0) + key(2, degrees * kPi / 180);
}

/// Coverage (alpha) averaged over the pixels of the ring r ± dr about the image centre
/// whose angle lies in [a0, a1) degrees (counter-clockwise from +x, image y up).
double ringCoverage(const Framebuffer& fb, double r, double dr, double a0, double a1) {
  const double pixelsPerUnit = fb.width / 2.6;
  double sum = 0;
  int n = 0;
  for (int y = 0; y < fb.height; ++y)
    for (int x = 0; x < fb.width; ++x) {
      const double px = (x + 0.5 - fb.width / 2.0) / pixelsPerUnit, py = (fb.height / 2.0 - y - 0.5) / pixelsPerUnit;
      const double rr = std::hypot(px, py);
      double a = std::atan2(py, px) * 180 / kPi;
      if (a < 0) a += 360;
      if (std::abs(rr - r) > dr || a < a0 || a >= a1) continue;
      sum += fb.rgba[4 * static_cast<size_t>(y * fb.width + x) + 3];
      ++n;
    }
  return n ? sum / n : -1;
}
}  // namespace

// A bar turning at constant angular speed covers each point of a ring of radius r for the
// time it takes to turn through 2·asin(w/r): coverage 2·asin(w/r)/Δθ, uniform across the
// swept sector away from its edges, zero outside. A path that is not SLERP (linear
// matrices, or NLERP over a wide angle) changes speed along the sweep and is not uniform.
TEST(RenderMotionBlur, ATurningBarCoversItsSectorUniformly) {
  const double w = 0.04, r = 1.0, sweep = 90;
  const double ramp = std::asin(w / r) * 180 / kPi + 2;  // the edges' ramps, and a margin for the ring's width
  const double expected = 2 * std::asin(w / r) / (sweep * kPi / 180);
  auto bins = [&](const std::string& interpolation) {
    const SceneDesc scene = loadSceneFromString(turningBar(w, sweep, interpolation), "bar.yaml");
    Renderer renderer(scene, RenderOptions{});
    const Framebuffer fb = renderer.render(1);
    std::vector<double> out;
    // The bar's two arms sweep [0°, 90°] and [180°, 270°]: 8 bins of each sector.
    for (double base : {0.0, 180.0})
      for (int b = 0; b < 8; ++b) {
        const double a0 = base + ramp + (sweep - 2 * ramp) * b / 8, a1 = base + ramp + (sweep - 2 * ramp) * (b + 1) / 8;
        out.push_back(ringCoverage(fb, r, 0.05, a0, a1));
      }
    out.push_back(ringCoverage(fb, r, 0.05, 100, 170));  // never swept
    out.push_back(ringCoverage(fb, r, 0.05, 280, 350));
    return out;
  };
  const std::vector<double> slerp = bins("slerp");
  for (size_t b = 0; b < 16; ++b) EXPECT_NEAR(slerp[b], expected, 0.04 * expected) << "bin " << b;
  EXPECT_EQ(slerp[16], 0);
  EXPECT_EQ(slerp[17], 0);
  // NLERP over 90° runs slower at the ends than in the middle: the same test sees it.
  const std::vector<double> nlerp = bins("nlerp");
  double lo = 1, hi = 0;
  for (size_t b = 0; b < 8; ++b) lo = std::min(lo, nlerp[b]), hi = std::max(hi, nlerp[b]);
  EXPECT_GT(hi / lo, 1.08) << "nlerp's speed varies along the sweep";
  const double nlerpSpread = hi / lo;
  lo = 1, hi = 0;
  for (size_t b = 0; b < 16; ++b) lo = std::min(lo, slerp[b]), hi = std::max(hi, slerp[b]);
  EXPECT_LT(hi / lo, 1.05) << "slerp's does not";
  std::printf("coverage %.4f (expected %.4f); max/min over the sector: slerp %.3f, nlerp %.3f\n", slerp[0], expected, hi / lo, nlerpSpread);
}

namespace {
/// A torus turning fast, a vase sliding, a camera dollying while its shutter is open.
const char* kMoving = R"(fps: 24
render: {resolution: [96, 64], samples: SAMPLES, seed: 5BLUR}
camera:
  position: {keys: [{frame: 1, value: [9, -12, 7]}, {frame: 10, value: [3, -14, 9]}]}
  look_at: [0, 0, 1.5]
  fov: {keys: [{frame: 1, value: 40}, {frame: 10, value: 34}]}
lights:
  - {type: point, position: [6, -4, 12], intensity: 300}
materials:
  clay: {color: [0.8, 0.75, 0.7], specular: 0.3, roughness: 0.3}
  dark: {color: [0.2, 0.2, 0.25]}
ground: {height: 0, material: clay, checker: {size: 1, material: dark}}
shapes:
  diamond: {profile: [[1, 2], [2, 1], [3, 2], [2, 3]], closed: true, segments: 24}
  vase: {profile: [[0, 0], [0.9, 0.05], [1.1, 0.8], [0.7, 1.8], [0.6, 3.0]], smooth: true, segments: 20}
objects:
  - name: torus
    shape: diamond
    material: clay
    pivot: [0, 0, 2]
    rotation: {keys: [{frame: 1, axis: [1, 1, 0], angle: 0}, {frame: 4, axis: [1, 1, 0], angle: 120}, {frame: 7, axis: [1, 1, 0], angle: 240}, {frame: 10, axis: [1, 1, 0], angle: 360}]}
  - name: vase
    shape: vase
    material: dark
    translation: {interpolation: catmull-rom, keys: [{frame: 1, value: [-3, 2, 0]}, {frame: 5, value: [-2, 0, 0]}, {frame: 10, value: [-4, -2, 0]}]}
)";

std::string moving(int samples, const std::string& blur) {
  std::string yaml = kMoving;
  yaml.replace(yaml.find("SAMPLES"), 7, std::to_string(samples));
  yaml.replace(yaml.find("BLUR"), 4, blur);
  return yaml;
}
}  // namespace

// Frame 5 with the shutter open over [4.5, 5.5] is the mean of the instants in it. The
// instants are frames of the same scene at 32 times the frame rate (keys are in seconds),
// so integer frames of that scene fall at the midpoints of 16 slices of the shutter.
TEST(RenderMotionBlur, ABlurredFrameIsTheMeanOfTheInstantsInItsShutter) {
  const SceneDesc blurred = loadSceneFromString(moving(64, ", motion_blur: {shutter: 1}"), "blurred.yaml");
  SceneDesc instants = loadSceneFromString(moving(16, ""), "instants.yaml");
  constexpr int kSlices = 16;
  instants.fps = blurred.fps * 2 * kSlices;
  Renderer a(blurred, RenderOptions{}), b(instants, RenderOptions{});
  const Framebuffer fb = a.render(5);
  std::vector<double> mean(fb.rgba.size(), 0);
  for (int j = 0; j < kSlices; ++j) {
    // Frame time 4.5 + (j + 0.5) / 16 of the scene at 24 fps.
    const int g = 1 + 2 * kSlices * (5 - 1) - kSlices + 2 * j + 1;
    const Framebuffer sub = b.render(g);
    for (size_t i = 0; i < mean.size(); ++i) mean[i] += sub.rgba[i] / kSlices;
  }
  SceneDesc unblurred = blurred;
  unblurred.render.motionBlur.reset();
  const Framebuffer instant = Renderer(unblurred, RenderOptions{}).render(5);
  auto rms = [&](const Framebuffer& x) {
    double s = 0;
    for (size_t i = 0; i < mean.size(); ++i) s += (x.rgba[i] - mean[i]) * (x.rgba[i] - mean[i]);
    return std::sqrt(s / static_cast<double>(mean.size()));
  };
  const double blurredRms = rms(fb), instantRms = rms(instant);
  std::printf("RMS against the mean of the instants: blurred %.4f, unblurred %.4f\n", blurredRms, instantRms);
  EXPECT_LT(blurredRms, 0.02) << "the blurred frame against the mean of 16 instants";
  EXPECT_GT(instantRms, 3 * blurredRms) << "the unblurred frame is far from that mean (the scene moves enough to tell)";
}

// The same bytes whatever the thread count, tile size or kernel build.
TEST(RenderMotionBlur, Deterministic) {
  std::string yaml = moving(3, ", motion_blur: {shutter: 0.8, position: end}, passes: [depth, normal, albedo, id, motion], max_depth: 2");
  yaml.replace(yaml.find("  fov: {keys"), 0, "  aperture_radius: {keys: [{frame: 1, value: 0.1}, {frame: 10, value: 0.4}]}\n");
  yaml.replace(yaml.find("lights:\n"), 8,
               "lights:\n  - {type: area, position: [0, 0, 9], size: [2, 1], intensity: 100, samples: 2}\n");
  yaml.replace(yaml.find("dark: {color: [0.2, 0.2, 0.25]}"), 31, "dark: {color: [0.2, 0.2, 0.25], reflectivity: 0.5}");
  const SceneDesc scene = loadSceneFromString(yaml, "det.yaml");
  auto renderWith = [&](int threads, int tile, const std::string& isa) {
    RenderOptions o;
    o.threads = threads, o.tileSize = tile, o.shadingIsa = isa;
    return Renderer(scene, o).render(6);
  };
  const Framebuffer base = renderWith(1, 16, "baseline");
  std::vector<Framebuffer> others{renderWith(2, 16, "baseline"), renderWith(2, 4, "baseline")};
  for (const std::string& isa : supportedShadingIsas()) others.push_back(renderWith(2, 8, isa));
  for (const Framebuffer& fb : others) {
    EXPECT_TRUE(sameBits(base.rgba, fb.rgba));
    EXPECT_TRUE(sameBits(base.pass(Pass::Depth), fb.pass(Pass::Depth)));
    EXPECT_TRUE(sameBits(base.pass(Pass::Normal), fb.pass(Pass::Normal)));
    EXPECT_TRUE(sameBits(base.pass(Pass::Id), fb.pass(Pass::Id)));
    EXPECT_TRUE(sameBits(base.pass(Pass::Motion), fb.pass(Pass::Motion)));
  }
}
