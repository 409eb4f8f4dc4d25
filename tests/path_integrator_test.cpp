// render.integrator: path. Pictures whose right answer is known in closed form (a white
// furnace, convex objects under a uniform sky), three estimators of one integral, and
// the same bits for any thread count, tile size and instruction set.
#include <algorithm>
#include <cmath>
#include <cstring>

#include <gtest/gtest.h>

#include "test_support.h"

#include "spindle/error.h"
#include "spindle/scene/scene_loader.h"
#include "spindle/trace/renderer.h"
#include "trace/bsdf.h"

using namespace spindle;
using spindle::test::renderOne;
using spindle::test::sameBits;
using spindle::test::sphereShape;

namespace {




double meanRed(const Framebuffer& fb) {
  double sum = 0;
  for (size_t i = 0; i < fb.pixelCount(); ++i) sum += fb.rgba[4 * i];
  return sum / static_cast<double>(fb.pixelCount());
}

/// The directional albedo at cos θo of a material, by the BSDF's definitions (bsdf.h)
/// evaluated in scalar code: the mean weight of its samples on an n x n stratified grid,
/// in the red channel. An independent check of the kernels' decoding and weights.
double closureAlbedo(const std::string& yamlMaterial, double cosO, int n = 256) {
  using namespace spindle::kernel_baseline;
  const SceneDesc scene = loadSceneFromString("camera: {position: [0, -5, 0], look_at: [0, 0, 0]}\nmaterials: {m: " + yamlMaterial + "}\n", "m.yaml");
  const MaterialTable t = makeMaterialTable({makeMaterial(scene.materials[0])});
  const float mu = static_cast<float>(cosO);
  float rough[3];
  SurfaceLane s = setupClosure(materialLane(t, 0, mu, false), mu, false, false, rough);
  s.n = s.ng = {0, 0, 1}, s.wo = {std::sqrt(1 - mu * mu), 0, mu};
  const Basis frame{{1, 0, 0}, {0, 1, 0}};
  double sum = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const float u2 = static_cast<float>(((i * 7919 + j * 104729) % 1000) + 0.5) / 1000;
      const BsdfSample b = sampleBsdf(s, frame, (i + 0.5f) / n, (j + 0.5f) / n, u2);
      if (b.ok) sum += b.weight[0];
    }
  return sum / (static_cast<double>(n) * n);
}

const std::string kDiamond = "shapes: {diamond: {profile: [[1, 2], [2, 1], [3, 2], [2, 3]], closed: true, segments: 64}}\n";
}  // namespace

// White furnace: a closed, concave surface of revolution of albedo 1 under a uniform sky
// of radiance 1 reflects exactly what falls on it, however many times light bounces
// between its parts: the image is 1 (within the noise of 64 samples), with and without a
// mirror share in the material (r + (1 − r)·1 = 1).
TEST(RenderPath, WhiteFurnaceIsOne) {
  for (const char* material : {"{color: [1, 1, 1]}", "{color: [1, 1, 1], reflectivity: 0.5}",
                               "{base_color: [1, 1, 1], base_metalness: 1, specular_roughness: 0.5}",
                               "{base_color: [1, 1, 1], coat_weight: 1, coat_roughness: 0.2}",
                               "{base_color: [1, 1, 1], base_diffuse_roughness: 1}",
                               "{transmission_weight: 1, specular_roughness: 0}", "{transmission_weight: 1, specular_roughness: 0.4}"}) {
    const std::string yaml = std::string("render: {resolution: [96, 72], samples: 64, integrator: path, max_depth: 64}\n") +
                             "background: [1, 1, 1]\ncamera: {position: [0, -9, 5], look_at: [0, 0, 2], fov: 45}\n"
                             "materials: {white: " + material + "}\n" + kDiamond +
                             "objects: [{name: torus, shape: diamond, material: white}]\n";
    const Framebuffer fb = renderOne(yaml);
    double mean = 0, worst = 0;
    for (size_t i = 0; i < fb.pixelCount(); ++i) {
      mean += fb.rgba[4 * i];
      worst = std::max(worst, std::abs(fb.rgba[4 * i] - 1.0));
    }
    mean /= static_cast<double>(fb.pixelCount());
    EXPECT_NEAR(mean, 1.0, 0.01) << material;
    // (Lambert's weights are all 1: no noise at all; the others' vary.)
    const bool exact = std::string(material).find("base_") == std::string::npos && std::string(material).find("transmission") == std::string::npos;
    EXPECT_LT(worst, exact ? 0.2 : 0.6) << material << ": no pixel strays far";
  }
}

// A convex diffuse object of albedo ρ under a uniform sky of radiance L (nothing else in
// the scene) sees only sky: every pixel on it is ρ·L.
TEST(RenderPath, ConvexDiffuseUnderUniformSkyIsAlbedoTimesSky) {
  const std::string yaml = "render: {resolution: [64, 64], samples: 64, integrator: path, film: {transparent: true}}\n"
                           "background: [2, 2, 2]\ncamera: {position: [0, -8, 0], look_at: [0, 0, 0], fov: 20}\n"
                           "materials: {grey: {color: [0.6, 0.3, 0.15]}}\n"
                           "shapes: {sphere: {profile: " + sphereShape(48) + ", segments: 96}}\n"
                           "objects: [{name: ball, shape: sphere, material: grey}]\n";
  const Framebuffer fb = renderOne(yaml);
  const double expected[3] = {1.2, 0.6, 0.3};
  double sum[3] = {};
  size_t n = 0;
  for (size_t i = 0; i < fb.pixelCount(); ++i) {
    if (fb.rgba[4 * i + 3] != 1) continue;  // wholly on the sphere
    ++n;
    for (int c = 0; c < 3; ++c) {
      sum[c] += fb.rgba[4 * i + c];
      ASSERT_NEAR(fb.rgba[4 * i + c], expected[c], 0.1 * expected[c]) << "pixel " << i << " channel " << c;
    }
  }
  ASSERT_GT(n, 500u);
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(sum[c] / static_cast<double>(n), expected[c], 0.01 * expected[c]) << c;
}

// The point and directional lights and the sky share one shadow ray per vertex, picked
// by their estimated irradiance: a convex diffuse ball of albedo ρ under a uniform sky L
// and a sun of irradiance E along l is ρ·(L + E·max(0, n·l)/π) at every pixel, from the
// normal pass; the mean over the ball within 1%, every pixel within its noise.
TEST(RenderPath, ConvexDiffuseUnderSkyAndSunIsAnalytic) {
  const std::string yaml = "render: {resolution: [64, 64], samples: 128, integrator: path, passes: [normal], film: {transparent: true}}\n"
                           "background: [0.5, 0.5, 0.5]\ncamera: {position: [0, -8, 0], look_at: [0, 0, 0], fov: 20}\n"
                           "lights: [{type: directional, direction: [-1, 1, -1], intensity: 3}]\n"
                           "materials: {grey: {color: [0.6, 0.6, 0.6]}}\n"
                           "shapes: {sphere: {profile: " + sphereShape(96) + ", segments: 192, smooth: true}}\n"
                           "objects: [{name: ball, shape: sphere, material: grey}]\n";
  const Framebuffer fb = renderOne(yaml);
  const double l[3] = {1 / std::sqrt(3.0), -1 / std::sqrt(3.0), 1 / std::sqrt(3.0)};  // towards the sun
  double sum = 0, expectedSum = 0;
  size_t n = 0;
  for (size_t i = 0; i < fb.pixelCount(); ++i) {
    if (fb.rgba[4 * i + 3] != 1) continue;
    const float* nrm = &fb.pass(Pass::Normal)[3 * i];
    const double len = std::sqrt(nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2]);
    if (len < 0.99) continue;  // an edge pixel: normals averaged
    const double cosL = (nrm[0] * l[0] + nrm[1] * l[1] + nrm[2] * l[2]) / len;
    const double expected = 0.6 * (0.5 + 3 * std::max(0.0, cosL) / kPi);
    ASSERT_NEAR(fb.rgba[4 * i], expected, 0.15 * expected + 0.02) << "pixel " << i;
    sum += fb.rgba[4 * i], expectedSum += expected, ++n;
  }
  ASSERT_GT(n, 500u);
  EXPECT_NEAR(sum / static_cast<double>(n), expectedSum / static_cast<double>(n), 0.01 * expectedSum / static_cast<double>(n));
}

// A convex rough conductor under a uniform sky: each pixel is ρ(view angle)·L, ρ the
// closure's directional albedo (gold: below 1, and rising towards grazing by its F82
// Fresnel factor). Pixels are binned by the cosine of their view angle (from the normal
// pass) and each bin's mean compared with the scalar BSDF's.
TEST(RenderPath, ConvexConductorUnderUniformSkyIsItsAlbedo) {
  const std::string gold = "{base_metalness: 1, base_color: [0.9, 0.6, 0.3], specular_roughness: 0.6}";
  const std::string yaml = "render: {resolution: [96, 96], samples: 128, integrator: path, passes: [normal], film: {transparent: true}}\n"
                           "background: [1, 1, 1]\ncamera: {position: [0, -60, 0], look_at: [0, 0, 0], fov: 2.2}\n"
                           "materials: {gold: " + gold + "}\n"
                           "shapes: {sphere: {profile: " + sphereShape(96) + ", segments: 192, smooth: true}}\n"
                           "objects: [{name: ball, shape: sphere, material: gold}]\n";
  const Framebuffer fb = renderOne(yaml);
  constexpr int kBins = 8;
  double value[kBins] = {}, expected[kBins] = {};
  int count[kBins] = {};
  double albedoAt[kBins + 1];
  for (int b = 0; b <= kBins; ++b) albedoAt[b] = closureAlbedo(gold, 0.2 + 0.8 * b / kBins);
  for (size_t i = 0; i < fb.pixelCount(); ++i) {
    if (fb.rgba[4 * i + 3] != 1) continue;
    const float* nrm = &fb.pass(Pass::Normal)[3 * i];
    const double len = std::sqrt(nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2]);
    const double cosO = -nrm[1] / len;  // the camera looks along +y from far away
    if (len < 0.99 || cosO < 0.2) continue;
    const double x = (cosO - 0.2) / 0.8 * kBins;
    const int b = std::min(kBins - 1, static_cast<int>(x));
    const double f = std::min(1.0, x - b);
    value[b] += fb.rgba[4 * i], expected[b] += albedoAt[b] + f * (albedoAt[b + 1] - albedoAt[b]), ++count[b];
  }
  for (int b = 0; b < kBins; ++b) {
    ASSERT_GT(count[b], 30) << "bin " << b;
    EXPECT_NEAR(value[b] / count[b], expected[b] / count[b], 0.02 * expected[b] / count[b]) << "bin " << b;
  }
}

// Multiple importance sampling: light sampling only, BSDF sampling only and their
// combination estimate one integral. A glossy floor and ball under a rectangle and a
// sphere light, a point and a directional light (picked per vertex against the sky) and a
// gradient sky (so the sky's sampling by its form is checked too), or
// lit by an emitting revolved lamp alone; direct light only, then two bounces: the three
// images have one mean, within their noise.
TEST(RenderPath, LightBsdfAndMisSamplingAgree) {
  const std::string lights =
      "background: {top: [0.3, 0.4, 0.9], bottom: [0.05, 0.05, 0.05]}\n"
      "lights:\n"
      "  - {type: area, shape: rectangle, position: [0, 0, 3], normal: [0, 0, -1], size: [2, 1.5], intensity: 20}\n"
      "  - {type: area, shape: sphere, position: [2, 1, 2], radius: 0.6, intensity: 15, color: [1, 0.8, 0.6]}\n"
      "  - {type: point, position: [-2, -1, 3], intensity: 8, color: [1, 0.9, 0.8]}\n"
      "  - {type: directional, direction: [1, 2, -3], intensity: 0.7}\n"
      "objects: [{name: ball, shape: sphere, material: ball, translation: [-0.8, 0, 1]}]\n";
  const std::string lamp =
      "background: [0, 0, 0]\n"
      "objects: [{name: ball, shape: sphere, material: ball, translation: [-0.8, 0, 1]},\n"
      "          {name: lamp, shape: sphere, material: lamp, translation: [1.2, 0.5, 2.2], scale: [0.5, 0.5, 0.3]}]\n";
  for (const std::string* lighting : {&lights, &lamp})
    for (const char* depth : {"0", "2"}) {
      double means[3];
      const char* modes[3] = {"mis", "light", "bsdf"};
      for (int m = 0; m < 3; ++m) {
        const std::string yaml =
            std::string("render: {resolution: [64, 48], samples: 256, integrator: path, max_depth: ") + depth +
            ", light_sampling: " + modes[m] + "}\n" + *lighting +
            "camera: {position: [0, -7, 4], look_at: [0, 0, 0.5], fov: 50}\n"
            "materials: {floor: {color: [0.5, 0.6, 0.5], specular: 0.5, roughness: 0.5}, "
            "ball: {color: [0.8, 0.8, 0.8], specular: 0.3, roughness: 0.4}, lamp: {color: [0.5, 0.5, 0.5], emission: [6, 5, 4]}}\n"
            "ground: {height: 0, material: floor}\n"
            "shapes: {sphere: {profile: " + sphereShape(32) + ", segments: 64}}\n";
        means[m] = meanRed(renderOne(yaml));
      }
      const char* what = lighting == &lights ? "lights and sky" : "an emitting lamp";
      EXPECT_NEAR(means[1], means[0], 0.015 * means[0]) << "light sampling against MIS, " << what << ", max_depth " << depth;
      EXPECT_NEAR(means[2], means[0], 0.015 * means[0]) << "BSDF sampling against MIS, " << what << ", max_depth " << depth;
    }
}

// render.clamp caps light from the second bounce on, never direct light: with a cap near
// 0 a frame keeps only its direct light, the frame of max_depth 0 (the same samples).
TEST(RenderPath, ClampKeepsDirectLight) {
  const std::string head = "render: {resolution: [48, 36], samples: 16, integrator: path, ";
  const std::string rest = "}\nbackground: {top: [0.5, 0.6, 0.9], bottom: [0.1, 0.1, 0.1]}\n"
                           "camera: {position: [0, -9, 5], look_at: [0, 0, 2], fov: 45}\n"
                           "lights: [{type: point, position: [3, -4, 8], intensity: 200}]\n"
                           "materials: {clay: {color: [0.8, 0.7, 0.6], specular: 0.3, roughness: 0.4}}\n"
                           "ground: {height: 0, material: clay}\n" + kDiamond +
                           "objects: [{name: torus, shape: diamond, material: clay}]\n";
  const Framebuffer clamped = renderOne(head + "max_depth: 6, clamp: 1e-7" + rest);
  const Framebuffer direct = renderOne(head + "max_depth: 0" + rest);
  const Framebuffer full = renderOne(head + "max_depth: 6" + rest);
  for (size_t i = 0; i < direct.rgba.size(); ++i) ASSERT_NEAR(clamped.rgba[i], direct.rgba[i], 1e-5) << i;
  EXPECT_GT(meanRed(full), meanRed(direct) * 1.05) << "bounced light adds to the picture";
}

// Path-traced frames are pure functions of the scene and frame: the same bits for 1 and
// 2 threads, any tile size, and every shading instruction set this CPU runs.
TEST(RenderPath, SameBitsForThreadsTilesAndIsas) {
  const std::string yaml = "render: {resolution: [61, 43], samples: 16, integrator: path, max_depth: 4, motion_blur: {shutter: 0.5}, "
                           "noise_threshold: 0.05, min_samples: 4}\n"
                           "background: {top: [0.4, 0.5, 0.9], bottom: [0.2, 0.2, 0.2]}\n"
                           "camera: {position: [0, -9, 5], look_at: [0, 0, 2], fov: 45, aperture_radius: 0.05}\n"
                           "lights: [{type: area, shape: sphere, position: [3, -2, 7], radius: 1, intensity: 300, samples: 2}]\n"
                           "materials: {clay: {color: [0.8, 0.7, 0.6], specular: 0.3, roughness: 0.4, reflectivity: 0.2}, "
                           "lamp: {emission: [3, 2, 1]}}\n"
                           "ground: {height: 0, material: clay}\n" + kDiamond +
                           "objects:\n"
                           "  - {name: torus, shape: diamond, material: clay, rotation: {keys: [{frame: 1, axis: [0, 0, 1], angle: 0},"
                           " {frame: 2, axis: [0, 0, 1], angle: 20}]}}\n"
                           "  - {name: lamp, shape: diamond, material: lamp, translation: [4, 3, 0], scale: [0.3, 0.3, 0.3]}\n";
  const Framebuffer one = renderOne(yaml, 1, 1, 16);
  EXPECT_TRUE(sameBits(one.rgba, renderOne(yaml, 1, 2, 16).rgba)) << "1 and 2 threads";
  EXPECT_TRUE(sameBits(one.rgba, renderOne(yaml, 1, 2, 8).rgba)) << "tiles of 16 and 8";
  for (const std::string& isa : supportedShadingIsas()) EXPECT_TRUE(sameBits(one.rgba, renderOne(yaml, 1, 2, 16, isa).rgba)) << isa;
}

// render.noise_threshold: pixels of plain sky (no noise: an error estimate of 0) stop
// at min_samples, pixels in soft light take more, and the picture is the one that every
// pixel at `samples` gives, within its noise. The samples pass says what each took.
TEST(RenderPath, AdaptiveSamplingStopsConvergedPixels) {
  const std::string head = "render: {resolution: [64, 48], samples: 128, integrator: path, max_depth: 1, passes: [samples]";
  const std::string rest = "}\nbackground: [0.3, 0.4, 0.6]\ncamera: {position: [0, -6, 1.5], look_at: [0, 0, 1], fov: 50}\n"
                           "lights: [{type: area, shape: sphere, position: [0, 0, 2.5], radius: 0.8, intensity: 40, samples: 1}]\n"
                           "materials: {floor: {color: [0.6, 0.6, 0.6]}}\nground: {height: 0, material: floor}\n";
  const Framebuffer full = renderOne(head + rest);
  const Framebuffer adaptive = renderOne(head + ", noise_threshold: 0.02, min_samples: 16" + rest);
  size_t sky = 0, more = 0;
  for (size_t i = 0; i < full.pixelCount(); ++i) {
    ASSERT_EQ(full.pass(Pass::Samples)[i], 128.0f);
    const float n = adaptive.pass(Pass::Samples)[i];
    ASSERT_GE(n, 16.0f);
    ASSERT_LE(n, 128.0f);
    if (i < 64 * 10) {  // the top rows see only sky
      ++sky;
      EXPECT_EQ(n, 16.0f) << "pixel " << i;
      EXPECT_NEAR(adaptive.rgba[4 * i], full.rgba[4 * i], 1e-5) << "the sky is the sky";
    }
    more += n > 16;
  }
  EXPECT_EQ(sky, 640u);
  EXPECT_GT(more, 500u) << "pixels on the softly lit floor keep sampling";
  EXPECT_NEAR(meanRed(adaptive), meanRed(full), 0.01 * meanRed(full));
  auto error = [&](const std::string& extra) {
    try {
      loadSceneFromString(head + extra + rest, "a.yaml");
    } catch (const SceneError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error(", min_samples: 8").find("only with noise_threshold"), std::string::npos);
  EXPECT_NE(error(", noise_threshold: 0.1, min_samples: 200").find("more than samples"), std::string::npos);
}

// What the scene format allows under each integrator.
TEST(RenderPath, SceneKeys) {
  const std::string base = "camera: {position: [0, -5, 0], look_at: [0, 0, 0]}\n";
  auto error = [&](const std::string& render) {
    try {
      loadSceneFromString("render: " + render + "\n" + base, "keys.yaml");
    } catch (const SceneError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(error("{integrator: path, max_depth: 64, clamp: 10, light_sampling: bsdf}"), "");
  EXPECT_NE(error("{integrator: path, max_depth: 65}").find("keys.yaml:1:39: render max_depth (integrator path): 65 is out of range [0, 64]"), std::string::npos);
  EXPECT_NE(error("{max_depth: 17}").find("path allows 64"), std::string::npos);
  EXPECT_NE(error("{clamp: 5}").find("only with integrator: path"), std::string::npos);
  EXPECT_NE(error("{light_sampling: mis}").find("only with integrator: path"), std::string::npos);
  EXPECT_NE(error("{integrator: bidirectional}").find("direct"), std::string::npos);
  EXPECT_EQ(loadSceneFromString("render: {integrator: path}\n" + base, "k.yaml").render.maxDepth, 8);
  EXPECT_EQ(loadSceneFromString(base, "k.yaml").render.maxDepth, 4) << "direct: a glass with walls is four surfaces deep";
  const SceneDesc warned = loadSceneFromString("render: {integrator: path}\nambient: [0.1, 0.1, 0.1]\n" + base, "k.yaml");
  ASSERT_EQ(warned.warnings.size(), 1u);
  EXPECT_NE(warned.warnings[0].find("k.yaml:2:10: ambient is ignored"), std::string::npos) << warned.warnings[0];
  EXPECT_TRUE(loadSceneFromString("ambient: [0.1, 0.1, 0.1]\n" + base, "k.yaml").warnings.empty());
}
