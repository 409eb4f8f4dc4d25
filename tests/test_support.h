#pragma once
// What the tests share, in one place: rendering a scene written inline, comparing frames
// bit for bit, pieces of test scenes, angles between rotations, and temporary folders.
#include <stdlib.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include "spindle/animation/interpolation.h"
#include "spindle/scene/scene_loader.h"
#include "spindle/support/constants.h"
#include "spindle/trace/renderer.h"

namespace spindle::test {

/// Frame `frame` of the scene `yaml`, rendered with these options.
inline Framebuffer renderOne(const std::string& yaml, int frame = 1, int threads = 0, int tile = 16, const std::string& isa = "auto") {
  const SceneDesc scene = loadSceneFromString(yaml, "test.yaml");
  RenderOptions options;
  options.threads = threads;
  options.tileSize = tile;
  options.shadingIsa = isa;
  return Renderer(scene, options).render(frame);
}

/// Two float buffers hold the same bits (NaNs included).
template <class A, class B>
bool sameBits(const std::vector<float, A>& a, const std::vector<float, B>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

/// A diamond torus turning 150° about (1, 1, 0) over frames 1-48 above a ground, lit by a
/// point light: a scene with something in every part of the frame loop.
inline const std::string kAnimatedTorus = R"(render: {resolution: [96, 64], samples: 4, seed: 7}
camera: {position: [9, -12, 7], look_at: [0, 0, 1.5], fov: 35}
lights: [{type: point, position: [6, -4, 12], intensity: 400}]
materials: {clay: {color: [0.8, 0.75, 0.7], specular: 0.3, roughness: 0.3}}
ground: {height: 0, material: clay}
shapes: {diamond: {profile: [[1, 2], [2, 1], [3, 2], [2, 3]], closed: true, segments: 32}}
objects:
  - name: torus
    shape: diamond
    material: clay
    rotation:
      keys:
        - {frame: 1, axis: [1, 1, 0], angle: 0}
        - {frame: 48, axis: [1, 1, 0], angle: 150}
)";

/// A unit sphere's profile: a semicircle from pole to pole in `points` steps, as YAML.
inline std::string sphereShape(int points) {
  std::string p = "[";
  for (int i = 0; i <= points; ++i) {
    const double a = -kPi / 2 + kPi * i / points;
    char buf[64];
    std::snprintf(buf, sizeof buf, "%s[%.17g, %.17g]", i ? ", " : "", (i == 0 || i == points) ? 0.0 : std::cos(a), std::sin(a));
    p += buf;
  }
  return p + "]";
}

/// The angle (radians) of the rotation between two orientations (q and -q are one).
inline double angleBetween(const glm::dquat& a, const glm::dquat& b) { return 2 * std::acos(std::min(1.0, std::abs(quatDot(a, b)))); }

/// A fresh folder, removed with everything in it afterwards.
struct TempDir {
  std::filesystem::path path;
  TempDir() {
    char tmpl[] = "/tmp/spindle-test-XXXXXX";
    path = mkdtemp(tmpl);
  }
  ~TempDir() { std::filesystem::remove_all(path); }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
};

/// A file's bytes.
inline std::string bytesOf(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

}  // namespace spindle::test
