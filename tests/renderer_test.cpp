// Pictures whose right answer is known in closed form, animation against static
// scenes, and determinism across thread counts and tile sizes.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "test_support.h"

#include "support/cpu_features.h"
#include "spindle/image/image_io.h"
#include "spindle/trace/renderer.h"
#include "spindle/scene/scene_loader.h"

using namespace spindle;
using spindle::test::kAnimatedTorus;
using spindle::test::renderOne;
using spindle::test::sameBits;
using spindle::test::sphereShape;

namespace {



}  // namespace

// A sphere of radius R at distance D subtends a disc of radius tan(asin(R/D)) on the image
// plane at unit distance (centred, so the silhouette is a circle). Its share of the
// image plane (2 tan(fov/2) · aspect by 2 tan(fov/2)) is the mean alpha.
TEST(RenderAnalytic, SphereCoverageMatchesAngularRadius) {
  const double D = 6, R = 1, fov = 30;
  const int W = 320, H = 240;
  const std::string yaml = "render: {resolution: [" + std::to_string(W) + ", " + std::to_string(H) +
                           "], samples: 16, film: {transparent: true}}\ncamera: {position: [0, -6, 0], look_at: [0, 0, 0], fov: 30}\n"
                           "shapes: {sphere: {profile: " + sphereShape(96) + ", segments: 384}}\n"
                           "objects: [{name: ball, shape: sphere}]\n";
  const Framebuffer fb = renderOne(yaml, 1);
  double alpha = 0;
  for (size_t i = 0; i < fb.pixelCount(); ++i) alpha += fb.rgba[4 * i + 3];
  const double t = std::tan(std::asin(R / D)), th = std::tan(fov * kPi / 360);
  const double expected = W * H * (kPi * t * t) / (4 * th * th * W / H);
  EXPECT_NEAR(alpha, expected, 0.01 * expected);
}

// material.emission under `direct`: an emitting surface is seen at its radiance (no
// light, no ambient: nothing else adds to it), mirrors show it, and it lights nothing:
// a white plane beside it stays black.
TEST(RenderEmission, SeenAtItsRadianceAndLightingNothing) {
  const std::string yaml =
      "render: {resolution: [64, 48], samples: 4, film: {transparent: true}}\nbackground: [0, 0, 0]\n"
      "camera: {position: [0, -6, 0], look_at: [0, 0, 0], fov: 40}\n"
      "materials: {lamp: {color: [0.5, 0.5, 0.5], emission: [2, 1, 0.5]}, white: {color: [1, 1, 1]}}\n"
      "ground: {height: -1.2, material: white}\n"
      "shapes: {sphere: {profile: " + sphereShape(32) + ", segments: 64}}\n"
      "objects: [{name: lamp, shape: sphere, material: lamp}]\n";
  const Framebuffer fb = renderOne(yaml, 1);
  size_t lamp = 0, ground = 0;
  for (size_t i = 0; i < fb.pixelCount(); ++i) {
    const float a = fb.rgba[4 * i + 3];
    const size_t x = i % 64, y = i / 64;
    if (a == 1 && x > 25 && x < 39 && y > 17 && y < 31) {  // well inside the sphere's disc (radius ~11 px)
      ++lamp;
      ASSERT_EQ(fb.rgba[4 * i + 0], 2.0f) << i;
      ASSERT_EQ(fb.rgba[4 * i + 1], 1.0f) << i;
      ASSERT_EQ(fb.rgba[4 * i + 2], 0.5f) << i;
    }
    if (y > 44) {  // the ground's near edge: lit by nothing
      ++ground;
      ASSERT_EQ(fb.rgba[4 * i + 0], 0.0f) << i;
    }
  }
  EXPECT_GT(lamp, 100u);
  EXPECT_GT(ground, 100u);
  // A mirror shows it: a smooth white conductor (its F82-tint Fresnel factor is 1 at
  // every angle) reflects the lamp at its radiance.
  std::string mirror = yaml;
  mirror.replace(mirror.find("white: {color: [1, 1, 1]}"), 25, "white: {base_color: [1, 1, 1], base_metalness: 1, specular_roughness: 0}");
  const Framebuffer m = renderOne(mirror, 1);
  float brightest = 0;
  for (size_t i = 0; i < m.pixelCount(); ++i)
    if (i / 64 > 40) brightest = std::max(brightest, m.rgba[4 * i + 0]);
  EXPECT_FLOAT_EQ(brightest, 2.0f) << "the lamp's red, seen in the mirror";
}

// A diffuse plane of albedo ρ under a directional light of irradiance E at incidence θ
// has radiance ρ E cos θ / π everywhere (no ambient, nothing else in view).
TEST(RenderAnalytic, DiffusePlaneFollowsCosineLaw) {
  const double albedo = 0.6, E = 2.0, theta = 60 * kPi / 180;
  const std::string yaml =
      "render: {resolution: [64, 48], samples: 4}\n"
      "camera: {position: [0, 0, 5], look_at: [0, 0.001, 0], fov: 30}\n"
      "lights: [{type: directional, direction: [" + std::to_string(std::sin(theta)) + ", 0, " + std::to_string(-std::cos(theta)) +
      "], intensity: 2}]\nmaterials: {m: {color: [0.6, 0.6, 0.6]}}\nground: {height: 0, material: m}\n";
  const Framebuffer fb = renderOne(yaml, 1);
  const double expected = albedo * E * std::cos(theta) / kPi;
  for (size_t i = 0; i < fb.pixelCount(); ++i) {
    ASSERT_NEAR(fb.rgba[4 * i + 0], expected, 1e-5 * expected);
    ASSERT_NEAR(fb.rgba[4 * i + 1], expected, 1e-5 * expected);
    ASSERT_EQ(fb.rgba[4 * i + 3], 1.0f);  // the ground covers every pixel
  }
}

// A point light of intensity I at height h over a diffuse plane: directly below it the
// irradiance is I / h², the radiance ρ I / (π h²).
TEST(RenderAnalytic, PointLightInverseSquare) {
  const std::string yaml =
      "render: {resolution: [33, 33], samples: 1}\n"
      "camera: {position: [0, 0, 10], look_at: [0, 0.0001, 0], fov: 1}\n"
      "lights: [{type: point, position: [0, 0, 4], intensity: 80}]\n"
      "materials: {m: {color: [0.5, 0.5, 0.5]}}\nground: {height: 0, material: m}\n";
  const Framebuffer fb = renderOne(yaml, 1);
  const size_t centre = 16 * 33 + 16;
  EXPECT_NEAR(fb.rgba[4 * centre], 0.5 * 80 / (kPi * 16), 1e-3 * 0.5 * 80 / (kPi * 16));
}

// Shadows: a disc over the ground, lit from 45°, casts its shadow 1.1 units towards -x.
// Seen from above (image x = world x), ground at x = -1.6 is in full shadow (no ambient:
// exactly 0) and ground at x = +1.6 has the point-light value ρ I cos θ / (π d²).
TEST(RenderAnalytic, ShadowOfADisc) {
  const std::string yaml =
      "render: {resolution: [32, 32], samples: 1}\n"
      "camera: {position: [0, 0, 10], look_at: [0, 0.0001, 0], fov: 30}\n"
      "lights: [{type: point, position: [10, 0, 10], intensity: 400}]\n"
      "materials: {m: {color: [0.5, 0.5, 0.5]}}\nground: {height: 0, material: m}\n"
      "shapes: {disc: {profile: [[0, 1], [1, 1], [1, 1.2], [0, 1.2]], closed: true, segments: 64}}\n"
      "objects: [{name: d, shape: disc, material: m}]\n";
  const Framebuffer fb = renderOne(yaml, 1);
  auto red = [&](int x, int y) { return fb.rgba[4 * static_cast<size_t>(y * 32 + x)]; };
  // Column px covers world x = ((px + 0.5) / 16 - 1) · 10 tan 15°.
  EXPECT_EQ(red(6, 16), 0.0f);
  const glm::dvec3 toLight(8.4, 0, 10);
  const double lit = 0.5 * 400 * (10 / glm::length(toLight)) / (kPi * glm::dot(toLight, toLight));
  EXPECT_NEAR(red(25, 16), lit, 0.05 * lit);
}


// The frame at a key time is, bit for bit, the static scene holding that key's transform.
TEST(RenderAnimation, KeyFrameEqualsStaticScene) {
  std::string still = kAnimatedTorus;
  const std::string track = "    rotation:\n      keys:\n        - {frame: 1, axis: [1, 1, 0], angle: 0}\n        - {frame: 48, axis: [1, 1, 0], angle: 150}\n";
  still.replace(still.find(track), track.size(), "    rotation: {axis: [1, 1, 0], angle: 150}\n");
  const Framebuffer a = renderOne(kAnimatedTorus, 48), b = renderOne(still, 48);
  EXPECT_TRUE(sameBits(a.rgba, b.rgba));
}

TEST(RenderAnimation, ConsecutiveFramesDiffer) {
  const SceneDesc scene = loadSceneFromString(kAnimatedTorus, "t.yaml");
  Renderer r(scene, {});
  const Framebuffer a = r.render(10), b = r.render(11);
  size_t differing = 0;
  for (size_t i = 0; i < a.rgba.size(); ++i) differing += a.rgba[i] != b.rgba[i];
  EXPECT_GT(differing, a.rgba.size() / 50);
}

// No pixel depends on the thread count, the tile size, or which frames a renderer drew
// before: the random numbers are hashes of (seed, frame, pixel, sample).
TEST(RenderDeterminism, ThreadsTilesAndOrder) {
  const Framebuffer one = renderOne(kAnimatedTorus, 20, 1, 16);
  const Framebuffer two = renderOne(kAnimatedTorus, 20, 2, 16);
  const Framebuffer tiles = renderOne(kAnimatedTorus, 20, 2, 4);
  const Framebuffer big = renderOne(kAnimatedTorus, 20, 2, 64);
  EXPECT_TRUE(sameBits(one.rgba, two.rgba));
  EXPECT_TRUE(sameBits(one.rgba, tiles.rgba));
  EXPECT_TRUE(sameBits(one.rgba, big.rgba));
  const SceneDesc scene = loadSceneFromString(kAnimatedTorus, "t.yaml");
  Renderer r(scene, {});
  r.render(3);
  r.render(40);
  EXPECT_TRUE(sameBits(one.rgba, r.render(20).rgba));
}

// Every build of the shading kernels (baseline x86-64, AVX2, AVX-512: whichever this CPU
// runs) gives the same bits in every pass, on a scene that takes every shading path:
// point, directional and both area lights, a mirror, a checker ground, flat, smooth and
// open two-sided shapes, several instances in one packet, and pixels past the edge.
TEST(RenderDeterminism, EveryShadingIsaGivesTheSameBits) {
  // A pinhole, and a thin lens (depth of field), as every ISA's kernels trace them.
  for (const std::string camera : {"camera: {position: [9, -12, 7], look_at: [0, 0, 1.5], fov: 40}",
                                   "camera: {position: [9, -12, 7], look_at: [0, 0, 1.5], fov: 40, aperture_radius: 0.3}"}) {
  SCOPED_TRACE(camera);
  std::string yaml = R"(render: {resolution: [90, 61], samples: 3, seed: 11, max_depth: 2, passes: [depth, normal, albedo, id]}
CAMERA
lights:
  - {type: point, position: [6, -4, 12], intensity: 300}
  - {type: directional, direction: [-1, 0.5, -2], intensity: 0.6}
  - {type: area, shape: sphere, position: [-5, -3, 8], radius: 1, intensity: 150, samples: 2}
  - {type: area, position: [0, 0, 9], size: [2, 1], intensity: 100, samples: 3}
materials:
  clay: {color: [0.8, 0.75, 0.7], specular: 0.3, roughness: 0.3}
  mirror: {color: [0.9, 0.9, 0.9], reflectivity: 0.7}
  dark: {color: [0.2, 0.2, 0.25]}
ground: {height: 0, material: clay, checker: {size: 1, material: dark}}
shapes:
  diamond: {profile: [[1, 2], [2, 1], [3, 2], [2, 3]], closed: true, segments: 24}
  vase: {profile: [[0, 0], [0.9, 0.05], [1.1, 0.8], [0.7, 1.8], [0.6, 3.0]], smooth: true, segments: 20}
  bowl: {profile: [[0.2, 0], [1, 0.3], [1.4, 1.2]], sweep: 200, segments: 16}
objects:
  - {name: torus, shape: diamond, material: mirror, rotation: {axis: [1, 1, 0], angle: 35}}
  - {name: vase, shape: vase, material: clay, translation: [-3, 2, 0]}
  - {name: bowl, shape: bowl, material: dark, translation: [2.5, -3, 0.2]}
)";
  yaml.replace(yaml.find("CAMERA"), 6, camera);
  const SceneDesc scene = loadSceneFromString(yaml, "isa.yaml");
  const std::vector<std::string> isas = supportedShadingIsas();
  ASSERT_FALSE(isas.empty());
  EXPECT_EQ(isas.front(), "baseline");
  auto renderWith = [&](const std::string& isa) {
    RenderOptions options;
    options.shadingIsa = isa;
    Renderer r(scene, options);
    EXPECT_EQ(r.shadingIsa(), isa == "auto" ? isas.back() : isa);
    return r.render(1);
  };
  const Framebuffer base = renderWith("baseline");
  for (const std::string& isa : isas) {
    SCOPED_TRACE(isa);
    const Framebuffer fb = renderWith(isa);
    EXPECT_TRUE(sameBits(base.rgba, fb.rgba));
    EXPECT_TRUE(sameBits(base.pass(Pass::Depth), fb.pass(Pass::Depth)));
    EXPECT_TRUE(sameBits(base.pass(Pass::Normal), fb.pass(Pass::Normal)));
    EXPECT_TRUE(sameBits(base.pass(Pass::Albedo), fb.pass(Pass::Albedo)));
    EXPECT_TRUE(sameBits(base.pass(Pass::Id), fb.pass(Pass::Id)));
  }
  renderWith("auto");
  if (camera.find("aperture") != std::string::npos) continue;
  RenderOptions bad;
  bad.shadingIsa = "avx9000";
  EXPECT_THROW(Renderer(scene, bad), RenderError);
  if (isas.size() < 2) std::printf("note: this CPU runs only the baseline kernels; nothing to compare\n");
  }
}

// A scale animated through zero to -1 renders every frame: the object vanishes at zero
// and comes back mirrored, its normals outward. A mirrored sphere is the same sphere:
// its coverage and normal pass match the unmirrored one's.
TEST(RenderAnimation, ScaleThroughZeroAndMirrored) {
  const std::string base = "frames: 1-5\nrender: {resolution: [96, 72], samples: 4, passes: [normal], film: {transparent: true}}\n"
                           "camera: {position: [0, -6, 0], look_at: [0, 0, 0], fov: 30}\n"
                           "shapes: {sphere: {profile: " + sphereShape(48) + ", segments: 96}}\n"
                           "objects:\n  - name: ball\n    shape: sphere\n";
  const SceneDesc s = loadSceneFromString(
      base + "    scale: {interpolation: linear, keys: [{frame: 1, value: [1, 1, 1]}, {frame: 5, value: [-1, 1, 1]}]}\n", "t.yaml");
  Renderer r(s, {});
  auto coverage = [](const Framebuffer& fb) {
    double a = 0;
    for (size_t i = 0; i < fb.pixelCount(); ++i) a += fb.rgba[4 * i + 3];
    return a;
  };
  const Framebuffer first = r.render(1), hidden = r.render(3), mirrored = r.render(5);
  EXPECT_GT(coverage(first), 100);
  EXPECT_EQ(coverage(hidden), 0) << "a zero scale hides the object";
  EXPECT_NEAR(coverage(mirrored), coverage(first), 0.01 * coverage(first));
  double sum = 0;
  size_t facing = 0, covered = 0;
  for (size_t i = 0; i < first.pixelCount(); ++i) {
    if (first.rgba[4 * i + 3] < 1 || mirrored.rgba[4 * i + 3] < 1) continue;
    ++covered;
    // Outward on a sphere seen from -y: towards the camera.
    facing += mirrored.pass(Pass::Normal)[3 * i + 1] < 0;
    for (int c = 0; c < 3; ++c) sum += std::abs(first.pass(Pass::Normal)[3 * i + c] - mirrored.pass(Pass::Normal)[3 * i + c]);
  }
  EXPECT_GT(covered, 100u);
  EXPECT_EQ(facing, covered) << "mirrored normals point outward";
  // The facets are the same; only pixels whose samples straddle a facet edge differ
  // (the sample pattern is not mirrored with the object).
  EXPECT_LT(sum / (3.0 * static_cast<double>(covered)), 0.005) << "the mirrored sphere's normals are the sphere's";
}

// Depth of field, a thin lens: a small sphere at the focus distance stays sharp; off
// focus its image is its own disc convolved with the circle of confusion, whose diameter
// on the plane in focus is 2R|d - s| / d. Measured by the coverage's second moment: for
// two discs of radii a and b convolved, mean r² = (a² + b²) / 2.
TEST(RenderDepthOfField, ThinLensCircleOfConfusion) {
  auto spotRadius = [](double distance, double aperture, double focus) {
    const std::string yaml = "render: {resolution: [128, 128], samples: 256, seed: 2, film: {transparent: true}}\n"
                             "camera: {position: [0, 0, 0], look_at: [0, 1, 0], fov: 10, aperture_radius: " + std::to_string(aperture) +
                             ", focus_distance: " + std::to_string(focus) + "}\n"
                             "materials: {m: {color: [0.5, 0.5, 0.5]}}\n"
                             "shapes: {ball: {profile: [[0, -0.01], [0.007, -0.007], [0.01, 0], [0.007, 0.007], [0, 0.01]]}}\n"
                             "objects: [{name: b, shape: ball, material: m, translation: [0, " + std::to_string(distance) + ", 0]}]\n";
    const Framebuffer fb = renderOne(yaml, 1);
    double sum = 0, moment = 0;
    for (int y = 0; y < 128; ++y)
      for (int x = 0; x < 128; ++x) {
        const double a = fb.rgba[4 * static_cast<size_t>(y * 128 + x) + 3];
        const double dx = x + 0.5 - 64, dy = y + 0.5 - 64;
        sum += a, moment += a * (dx * dx + dy * dy);
      }
    return std::sqrt(2 * moment / sum);
  };
  const double tanHalf = std::tan(5 * kPi / 180), pixelsPerUnitAt1 = 64 / tanHalf;
  const double ball = 0.01 * pixelsPerUnitAt1 / 5;                     // its own radius at d = 5, pixels
  const double blur = 0.5 * (2 * 0.2 * 5 / 5) * pixelsPerUnitAt1 / 10;  // half the circle on the focus plane
  EXPECT_NEAR(spotRadius(5, 0.2, 10), std::sqrt(ball * ball + blur * blur), 0.05 * blur);
  EXPECT_NEAR(spotRadius(5, 0, 10), ball, 0.5);        // a pinhole
  EXPECT_NEAR(spotRadius(10, 0.2, 10), ball / 2, 0.5);  // in focus: sharp, whatever the lens
}

// A material's index in the scene's list changes no pixel: packets that mix materials
// past the 32nd (the upper half of the decoder's mask of materials present) and past the
// 64th (decoded lane by lane) give the bits that the same materials give as the only ones.
TEST(RenderMaterials, IndexInTheListChangesNoPixel) {
  auto sceneWith = [](const std::vector<int>& declared) {
    std::string yaml = R"(render: {resolution: [80, 54], samples: 2, seed: 3, max_depth: 2, passes: [albedo]}
camera: {position: [9, -12, 7], look_at: [0, 0, 1.5], fov: 40}
lights: [{type: point, position: [6, -4, 12], intensity: 300}]
materials:
)";
    for (int m : declared) {
      char line[160];
      std::snprintf(line, sizeof line, "  m%d: {color: [%.3f, %.3f, %.3f], specular: %.2f, reflectivity: %.2f}\n", m,
                    0.1 + 0.8 * ((m * 37) % 70) / 70.0, 0.1 + 0.8 * ((m * 11) % 70) / 70.0, 0.1 + 0.8 * m / 70.0,
                    m % 2 ? 0.3 : 0.0, m == 66 ? 0.5 : 0.0);
      yaml += line;
    }
    yaml += R"(ground: {height: 0, material: m1, checker: {size: 0.5, material: m45}}
shapes:
  diamond: {profile: [[1, 2], [2, 1], [3, 2], [2, 3]], closed: true, segments: 24}
  vase: {profile: [[0, 0], [0.9, 0.05], [1.1, 0.8], [0.7, 1.8], [0.6, 3.0]], smooth: true, segments: 20}
objects:
  - {name: torus, shape: diamond, material: m40, rotation: {axis: [1, 1, 0], angle: 35}}
  - {name: vase, shape: vase, material: m66, translation: [-3, 2, 0]}
  - {name: small, shape: vase, material: m5, translation: [2.5, -3, 0], scale: [0.5, 0.5, 0.5]}
)";
    return loadSceneFromString(yaml, "materials.yaml");
  };
  std::vector<int> all(70);
  for (int m = 0; m < 70; ++m) all[static_cast<size_t>(m)] = m;
  const SceneDesc many = sceneWith(all), few = sceneWith({1, 5, 40, 45, 66});
  ASSERT_EQ(many.materials.size(), 70u);
  for (const std::string& isa : supportedShadingIsas()) {
    SCOPED_TRACE(isa);
    RenderOptions options;
    options.shadingIsa = isa;
    const Framebuffer a = Renderer(many, options).render(1), b = Renderer(few, options).render(1);
    EXPECT_TRUE(sameBits(a.rgba, b.rgba));
    EXPECT_TRUE(sameBits(a.pass(Pass::Albedo), b.pass(Pass::Albedo)));
  }
}
