// The packet kernels (every build this CPU runs) against a scalar reference that calls
// the kernels' own definitions of the lights and the BSDF (lights.h, bsdf.h) one lane at
// a time: for each light type and the sky, a glossy ground plane seen from above is
// rendered by both integrators, and each pixel where the picture is smooth must match
// the reference evaluated at the pixel's centre (analytic camera ray, analytic ground
// hit, the light's sample and the BSDF, unshadowed; area lights integrated on a fine
// stratified grid). What the lane loops do around the definitions (ray generation, hit
// decoding, shadow packets, the film) must not change what the definitions say.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "spindle/animation/animation.h"
#include "spindle/scene/scene_loader.h"
#include "spindle/trace/renderer.h"
#include "spindle/support/constants.h"
#include "trace/bsdf.h"
#include "trace/lights.h"

using namespace spindle;
using namespace spindle::kernel_baseline;  // the definitions, as the baseline kernels compile them

namespace {

/// Under `path` (direct light only: max_depth 0), the sky is black: a sky that lit the
/// ground would be a light of its own, picked against the others, whose noise this
/// comparison of definitions has no use for.
std::string sceneWith(const std::string& light, const std::string& integrator) {
  const bool path = integrator == "path";
  return "render: {resolution: [48, 32], samples: 64, seed: 5, integrator: " + integrator + (path ? ", max_depth: 0" : "") + "}\n"
         "camera: {position: [0, -6, 5], look_at: [0, 4, 1], fov: 60}\n" +
         std::string(path ? "background: [0, 0, 0]\n" : "background: {top: [0.2, 0.3, 0.9], bottom: [0.9, 0.8, 0.6]}\nambient: [0.02, 0.03, 0.04]\n") +
         "lights: [" + light + "]\n"
         "materials: {m: {color: [0.7, 0.5, 0.3], specular: 0.4, roughness: 0.55}}\n"
         "ground: {height: 0, material: m}\n"
         "shapes: {s: {profile: [[0, 0], [0.1, 0], [0, 0.1]], closed: true, segments: 8}}\n"
         // The one object is behind the camera: the picture is the ground and the sky.
         "objects: [{name: away, shape: s, material: m, translation: [0, -40, 1]}]\n";
}

/// What the scalar path says a camera ray through image point (x, y) (pixels, from
/// the top left) brings back.
glm::vec3 reference(const SceneDesc& scene, const CameraState& cam, double x, double y) {
  const RenderSettings& rs = scene.render;
  const double tanHalf = std::tan(cam.fovDegrees * kPi / 360), aspect = double(rs.width) / rs.height;
  const double sx = (2 * x / rs.width - 1) * tanHalf * aspect, sy = (1 - 2 * y / rs.height) * tanHalf;
  const glm::vec3 dir = glm::normalize(glm::vec3(cam.forward + sx * cam.right + sy * cam.up));
  const glm::vec3 origin(cam.position);
  const Background sky{glm::vec3(scene.background.top), glm::vec3(scene.background.bottom)};
  if (!(dir.z < 0)) return sky.at(dir.z);
  const float t = (static_cast<float>(scene.ground.height) - origin.z) / dir.z;
  const glm::vec3 p = origin + t * dir;
  const Material m = makeMaterial(scene.materials[static_cast<size_t>(scene.ground.material)]);
  // The ground is a sheet (it bounds no solid), seen from above.
  const MaterialTable table = makeMaterialTable({m});
  float rough[3];
  SurfaceLane surface = setupClosure(materialLane(table, 0, -dir.z, false), -dir.z, false, true, rough);
  surface.n = surface.ng = {0, 0, 1}, surface.wo = {-dir.x, -dir.y, -dir.z};
  glm::vec3 sum(0);
  if (scene.render.integrator == Integrator::Direct)  // ambient stands in for bounced light under direct only
    for (int c = 0; c < 3; ++c) sum[c] = static_cast<float>(scene.ambient[c]) * rough[c];
  for (const LightDesc& desc : scene.lights) {
    const Light light = makeLight(desc);
    const int k = desc.type == LightType::Area ? 48 : 1;  // k x k stratified samples
    glm::vec3 e(0);
    for (int a = 0; a < k; ++a)
      for (int b = 0; b < k; ++b) {
        LightSample ls{};
        switch (light.type) {  // (no default: a new light type must be added to the reference)
          case LightType::Point: ls = samplePointLight(light, p.x, p.y, p.z); break;
          case LightType::Directional: ls = sampleDirectionalLight(light); break;
          case LightType::Area: ls = sampleAreaLight(light, {p.x, p.y, p.z}, (a + 0.5f) / k, (b + 0.5f) / k, 1); break;
        }
        if (!ls.ok) continue;
        const BsdfValue f = evalBsdf(surface, ls.wi);
        for (int c = 0; c < 3; ++c) e[c] += f.fcos[c] * ls.Li[c];
      }
    sum += e / static_cast<float>(k * k);
  }
  return sum;
}

void expectAgreementUnder(const std::string& light, const std::string& integrator) {
  const SceneDesc scene = loadSceneFromString(sceneWith(light, integrator), "lights.yaml");
  const CameraState cam = evaluate(scene, 1).camera;
  const int w = scene.render.width, h = scene.render.height;
  for (const std::string& isa : supportedShadingIsas()) {
    RenderOptions options;
    options.shadingIsa = isa;
    Renderer renderer(scene, options);
    const Framebuffer fb = renderer.render(1);
    int compared = 0, sky = 0;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const glm::vec3 c = reference(scene, cam, x + 0.5, y + 0.5);
        // Only where the picture is smooth across the pixel (not the horizon, not a
        // highlight's edge): there a pixel's mean is its centre's value.
        float spread = 0;
        for (double dx : {0.05, 0.95})
          for (double dy : {0.05, 0.95}) {
            const glm::vec3 corner = reference(scene, cam, x + dx, y + dy);
            spread = std::max(spread, glm::length(corner - c) / std::max(glm::length(c), 1e-6f));
          }
        if (spread > 0.04f) continue;
        ++compared;
        sky += y < h / 4;
        const size_t i = 4 * (static_cast<size_t>(y) * static_cast<size_t>(w) + static_cast<size_t>(x));
        for (int ch = 0; ch < 3; ++ch)
          EXPECT_NEAR(fb.rgba[i + static_cast<size_t>(ch)], c[ch], 0.015f * c[ch] + 2e-4f)
              << light << ", " << integrator << ", " << isa << ", pixel (" << x << ", " << y << "), channel " << ch;
      }
    // (Under path, without ambient light, the far ground is dark and changes fast across
    // a pixel relative to its value: fewer pixels count as smooth.)
    EXPECT_GT(compared, w * h / (integrator == "path" ? 6 : 3)) << light << ", " << integrator << ": too few smooth pixels to compare ("
                                                                << compared << ")";
    EXPECT_GT(sky, 0) << "the sky is in the picture";
  }
}

void expectAgreement(const std::string& light) {
  expectAgreementUnder(light, "direct");
  expectAgreementUnder(light, "path");
}

}  // namespace

TEST(LightAgreement, PointLight) { expectAgreement("{type: point, position: [1, 3, 4], intensity: 30}"); }

TEST(LightAgreement, DirectionalLight) { expectAgreement("{type: directional, direction: [0.3, 0.5, -1], intensity: 2}"); }

TEST(LightAgreement, RectangleAreaLight) {
  expectAgreement("{type: area, shape: rectangle, position: [0, 2, 3], normal: [0, 0, -1], size: [2, 1], intensity: 15, samples: 64}");
}

TEST(LightAgreement, SphereAreaLight) {
  expectAgreement("{type: area, shape: sphere, position: [-1, 3, 2.5], radius: 0.6, intensity: 15, samples: 64}");
}
