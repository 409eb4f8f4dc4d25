// OpenPBR materials rendered, against closed forms: a smooth dielectric's reflectance
// per pixel against the exact Fresnel formula; a tinted glass slab at normal incidence
// against reflectance plus transmittance with its interreflections; the direct and path
// integrators agreeing on chains of smooth glass and mirror bounces; glass's shadow under
// `direct`; the same bits for any threads, tiles and instruction sets.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "test_support.h"

#include "spindle/animation/animation.h"
#include "spindle/scene/scene_loader.h"
#include "spindle/trace/renderer.h"

using namespace spindle;
using spindle::test::renderOne;
using spindle::test::sameBits;
using spindle::test::sphereShape;

namespace {

double fresnel(double c, double eta) {
  const double s2 = (1 - c * c) / (eta * eta);
  if (s2 >= 1) return 1;
  const double t = std::sqrt(1 - s2), rs = (c - eta * t) / (c + eta * t), rp = (eta * c - t) / (eta * c + t);
  return 0.5 * (rs * rs + rp * rp);
}

/// A wide disc of glass `thickness` thick, its top face at z = thickness: a solid (its
/// profile's ends are on the axis).
std::string slab(double thickness) {
  const std::string t = std::to_string(thickness);
  return "shapes: {slab: {profile: [[0, 0], [60, 0], [60, " + t + "], [0, " + t + "]], segments: 64}}\n";
}

/// The direction of the camera ray through image point (x, y) (pixels from the top left).
glm::dvec3 cameraRay(const SceneDesc& scene, double x, double y) {
  const CameraState cam = evaluate(scene, 1).camera;
  const RenderSettings& rs = scene.render;
  const double tanHalf = std::tan(cam.fovDegrees * kPi / 360), aspect = double(rs.width) / rs.height;
  const double sx = (2 * x / rs.width - 1) * tanHalf * aspect, sy = (1 - 2 * y / rs.height) * tanHalf;
  return glm::normalize(cam.forward + sx * cam.right + sy * cam.up);
}

}  // namespace

// A smooth dielectric over a black base under a uniform sky of 1: each pixel is the exact
// unpolarised Fresnel reflectance at its view angle, under both integrators.
TEST(MaterialRender, SmoothDielectricReflectsTheFresnelFactorPerPixel) {
  for (const char* integrator : {"direct", "path"}) {
    const std::string yaml = std::string("render: {resolution: [64, 48], samples: 16, integrator: ") + integrator +
                             ", max_depth: 1}\nbackground: [1, 1, 1]\n"
                             "camera: {position: [0, -6, 4], look_at: [0, 6, 0.5], fov: 60}\n"
                             "materials: {glaze: {base_color: [0, 0, 0], specular_roughness: 0, specular_ior: 1.5}}\n" +
                             slab(0.5) + "objects: [{name: slab, shape: slab, material: glaze}]\n";
    const SceneDesc scene = loadSceneFromString(yaml, "fresnel.yaml");
    const Framebuffer fb = renderOne(yaml);
    int compared = 0;
    for (int y = 0; y < 48; ++y)
      for (int x = 0; x < 64; ++x) {
        // The mean of F over the pixel (a 4x4 grid), where every point sees the slab's top.
        double expected = 0;
        bool top = true;
        for (int a = 0; a < 4; ++a)
          for (int b = 0; b < 4; ++b) {
            const glm::dvec3 d = cameraRay(scene, x + (a + 0.5) / 4, y + (b + 0.5) / 4);
            const double t = (0.5 - 4) / d.z;  // to the slab's top face
            top &= d.z < -0.05 && std::hypot(t * d.x, -6 + t * d.y) < 50;
            expected += fresnel(-d.z, 1.5) / 16;
          }
        if (!top) continue;
        ++compared;
        const float v = fb.rgba[4 * (static_cast<size_t>(y) * 64 + static_cast<size_t>(x))];
        EXPECT_NEAR(v, expected, 0.01 * expected + 5e-4) << integrator << ", pixel (" << x << ", " << y << ")";
      }
    EXPECT_GT(compared, 64 * 48 / 2) << integrator;
  }
}

// A slab of tinted glass seen at normal incidence under a uniform sky of 1, above and
// below: reflectance plus transmittance, with the light bouncing between its faces, is
// R + (1-R)²Rc²/(1-R²c²) + (1-R)²c/(1-R²c²), c the tint of one pass (Beer-Lambert:
// transmission_color at transmission_depth, here the slab's thickness).
TEST(MaterialRender, TintedSlabAtNormalIncidenceMatchesTheClosedForm) {
  const double R = fresnel(1, 1.5), tint[3] = {0.5, 0.7, 0.9};
  for (const char* integrator : {"direct", "path"}) {
    const std::string yaml = std::string("render: {resolution: [16, 16], samples: ") + (std::string(integrator) == "path" ? "256" : "4") +
                             ", integrator: " + integrator + ", max_depth: 16}\nbackground: [1, 1, 1]\n"
                             "camera: {position: [0, 0, 10], look_at: [0, 0, 0], up: [0, 1, 0], fov: 6}\n"
                             "materials: {glass: {transmission_weight: 1, specular_roughness: 0, specular_ior: 1.5, "
                             "transmission_color: [0.5, 0.7, 0.9], transmission_depth: 0.5}}\n" +
                             slab(0.5) + "objects: [{name: slab, shape: slab, material: glass}]\n";
    const Framebuffer fb = renderOne(yaml);
    for (int ch = 0; ch < 3; ++ch) {
      const double c = tint[ch], k = 1 - R * R * c * c;
      const double expected = R + (1 - R) * (1 - R) * R * c * c / k + (1 - R) * (1 - R) * c / k;
      double mean = 0;
      for (size_t i = 0; i < fb.pixelCount(); ++i) mean += fb.rgba[4 * i + static_cast<size_t>(ch)];
      mean /= static_cast<double>(fb.pixelCount());
      EXPECT_NEAR(mean, expected, (std::string(integrator) == "path" ? 0.01 : 0.002) * expected) << integrator << ", channel " << ch;
    }
  }
}

// Chains of smooth bounces (a glass ball, a mirror ball, a gradient sky, nothing else):
// the direct integrator traces them exactly, the path integrator samples them; the two
// agree (the mean, and pixel by pixel within the path's noise).
TEST(MaterialRender, DirectAndPathAgreeOnSmoothGlassAndMirrorChains) {
  const std::string rest = ", max_depth: 12}\nbackground: {top: [0.2, 0.4, 0.9], bottom: [0.9, 0.7, 0.4]}\n"
                           "camera: {position: [0, -7, 1.5], look_at: [0, 0, 0.5], fov: 40}\n"
                           "materials: {glass: {transmission_weight: 1, specular_roughness: 0, specular_ior: 1.5},"
                           " mirror: {base_metalness: 1, base_color: [0.9, 0.8, 0.6], specular_roughness: 0}}\n"
                           "shapes: {ball: {profile: " + sphereShape(48) + ", smooth: true, segments: 96}}\n"
                           "objects: [{name: glass, shape: ball, material: glass, translation: [-1.1, 0, 0.5]},"
                           " {name: mirror, shape: ball, material: mirror, translation: [1.1, 0.5, 0.5]}]\n";
  const Framebuffer direct = renderOne("render: {resolution: [48, 32], samples: 16, integrator: direct" + rest);
  const Framebuffer path = renderOne("render: {resolution: [48, 32], samples: 512, integrator: path" + rest);
  double sumD = 0, sumP = 0, diff = 0;
  for (size_t i = 0; i < direct.pixelCount(); ++i)
    for (int ch = 0; ch < 3; ++ch) {
      const double d = direct.rgba[4 * i + static_cast<size_t>(ch)], p = path.rgba[4 * i + static_cast<size_t>(ch)];
      sumD += d, sumP += p, diff += std::abs(d - p);
    }
  EXPECT_NEAR(sumP, sumD, 0.01 * sumD) << "the means";
  EXPECT_LT(diff / sumD, 0.03) << "pixel by pixel";
}

// Under `direct`, glass casts the shadow of its transmission at normal incidence: a thin
// sheet of clear glass between a directional light and a white floor lets (1 - R')
// through, R' the sheet's reflectance with its interreflections.
TEST(MaterialRender, GlassShadowUnderDirectIsItsTransmission) {
  const double R = fresnel(1, 1.5), sheet = R + (1 - R) * (1 - R) * R / (1 - R * R);
  // The pane hangs between the light (straight above) and the floor; the camera is under
  // the pane, looking down at the floor.
  auto render = [](const std::string& pane) {
    const std::string yaml = "render: {resolution: [16, 16], samples: 1}\nbackground: [0, 0, 0]\n"
                             "camera: {position: [0, -3, 1], look_at: [0, 0, 0], fov: 20}\n"
                             "lights: [{type: directional, direction: [0, 0, -1], intensity: 1}]\n"
                             "materials: {floor: {color: [1, 1, 1]}, pane: " + pane + "}\n"
                             "ground: {height: 0, material: floor}\n"
                             "shapes: {disc: {profile: [[0, 0], [40, 0]], segments: 64}}\n"
                             "objects: [{name: pane, shape: disc, material: pane, translation: [0, 0, 2]}]\n";
    return renderOne(yaml);
  };
  const Framebuffer clear = render("{transmission_weight: 1, specular_roughness: 0, geometry_thin_walled: true}");
  const Framebuffer opaque = render("{base_color: [0.5, 0.5, 0.5]}");
  const size_t centre = 4 * (8 * 16 + 8);
  const double lit = 1 / kPi;  // a white Lambert floor under irradiance 1
  EXPECT_NEAR(clear.rgba[centre], lit * (1 - sheet), 1e-4) << "the sheet lets 1 - R' through";
  EXPECT_EQ(opaque.rgba[centre], 0.0f) << "an opaque pane's shadow is black";
}

// Glass, metal and a coat, in both integrators: the same bits for any thread count,
// tile size and instruction set.
TEST(MaterialRender, SameBitsForThreadsTilesAndIsas) {
  for (const char* integrator : {"direct", "path"}) {
    const std::string yaml = std::string("render: {resolution: [41, 29], samples: 8, integrator: ") + integrator +
                             ", max_depth: 6}\nbackground: {top: [0.4, 0.5, 0.9], bottom: [0.3, 0.3, 0.3]}\n"
                             "camera: {position: [0, -7, 2], look_at: [0, 0, 0.7], fov: 45}\n"
                             "lights: [{type: point, position: [3, -3, 6], intensity: 80}]\n"
                             "materials: {glass: {transmission_weight: 1, specular_roughness: 0.2, transmission_color: [0.8, 0.9, 1],"
                             " transmission_depth: 1}, gold: {base_metalness: 1, base_color: [1, 0.8, 0.4], specular_roughness: 0.3},"
                             " lacquer: {base_color: [0.6, 0.1, 0.1], coat_weight: 1, coat_roughness: 0.1, base_diffuse_roughness: 0.5, geometry_opacity: 0.7},"
                             " floor: {base_color: [0.7, 0.7, 0.7], specular_roughness: 0.6}}\n"
                             "ground: {height: 0, material: floor}\n"
                             "shapes: {ball: {profile: " + sphereShape(24) + ", smooth: true, segments: 48}}\n"
                             "objects: [{name: a, shape: ball, material: glass, translation: [-1.8, 0, 1]},"
                             " {name: b, shape: ball, material: gold, translation: [0, 0.5, 1]},"
                             " {name: c, shape: ball, material: lacquer, translation: [1.8, 0, 1]}]\n";
    const Framebuffer one = renderOne(yaml, 1, 1, 16);
    EXPECT_TRUE(sameBits(one.rgba, renderOne(yaml, 1, 2, 16).rgba)) << integrator << ": 1 and 2 threads";
    EXPECT_TRUE(sameBits(one.rgba, renderOne(yaml, 1, 2, 8).rgba)) << integrator << ": tiles of 16 and 8";
    for (const std::string& isa : supportedShadingIsas())
      EXPECT_TRUE(sameBits(one.rgba, renderOne(yaml, 1, 2, 16, isa).rgba)) << integrator << ", " << isa;
  }
}

// geometry_opacity: a cut-out is there with chance o, else light goes straight through;
// shadows and coverage follow it.
TEST(MaterialRender, CutOutOfOpacityZeroIsNotThere) {
  for (const char* integrator : {"direct", "path"}) {
    const std::string head = std::string("render: {resolution: [48, 32], samples: 16, integrator: ") + integrator +
                             "}\nbackground: {top: [0.3, 0.4, 0.8], bottom: [0.7, 0.7, 0.7]}\n"
                             "camera: {position: [0, -6, 2], look_at: [0, 0, 0.8], fov: 40}\n"
                             "lights: [{type: directional, direction: [0.3, 0.5, -1], intensity: 2}]\n"
                             "materials: {floor: {color: [0.6, 0.6, 0.6]}, ghost: {base_color: [0.9, 0.2, 0.1], geometry_opacity: 0}}\n"
                             "ground: {height: 0, material: floor}\n"
                             "shapes: {ball: {profile: " + sphereShape(24) + ", segments: 48}}\n";
    const Framebuffer without = renderOne(head + "objects: [{name: away, shape: ball, material: ghost, translation: [0, 60, 1]}]\n");
    const Framebuffer ghost = renderOne(head + "objects: [{name: ghost, shape: ball, material: ghost, translation: [0, 0, 1]}]\n");
    double worst = 0, sum = 0, sumG = 0;
    for (size_t i = 0; i < without.rgba.size(); i += 4)
      for (int c = 0; c < 3; ++c) {
        const double a = without.rgba[i + static_cast<size_t>(c)], b = ghost.rgba[i + static_cast<size_t>(c)];
        worst = std::max(worst, std::abs(a - b)), sum += a, sumG += b;
      }
    EXPECT_NEAR(sumG, sum, 0.01 * sum) << integrator << ": the picture without it";
    if (std::string(integrator) == "direct") {
      EXPECT_LT(worst, 2e-3) << "direct: pixel by pixel, its shadow included";
    }
  }
}

TEST(MaterialRender, CutOutShadowAndCoverageAreItsOpacity) {
  for (const char* integrator : {"direct", "path"}) {
    // A pane of opacity 0.4 between a light straight above and a white floor; the camera
    // under the pane looks down at the floor: (1 - 0.4) of the light comes through.
    const std::string yaml = std::string("render: {resolution: [16, 16], samples: 4, integrator: ") + integrator +
                             ", max_depth: 0}\nbackground: [0, 0, 0]\n"
                             "camera: {position: [0, -3, 1], look_at: [0, 0, 0], fov: 20}\n"
                             "lights: [{type: directional, direction: [0, 0, -1], intensity: 1}]\n"
                             "materials: {floor: {color: [1, 1, 1]}, pane: {base_color: [0.5, 0.5, 0.5], geometry_opacity: 0.4}}\n"
                             "ground: {height: 0, material: floor}\n"
                             "shapes: {disc: {profile: [[0, 0], [40, 0]], segments: 64}}\n"
                             "objects: [{name: pane, shape: disc, material: pane, translation: [0, 0, 2]}]\n";
    const Framebuffer fb = renderOne(yaml);
    EXPECT_NEAR(fb.rgba[4 * (8 * 16 + 8)], 0.6 / kPi, 1e-4) << integrator << ": the shadow lets 1 - opacity through";
  }
  // On a transparent film, a cut-out with nothing behind it covers its opacity, and the
  // sky through it is the compositor's (not drawn).
  for (const char* integrator : {"direct", "path"}) {
    const std::string yaml = std::string("render: {resolution: [16, 16], samples: 4, integrator: ") + integrator +
                             ", film: {transparent: true}}\nbackground: [1, 1, 1]\n"
                             "camera: {position: [0, 0, 5], look_at: [0, 0, 0], up: [0, 1, 0], fov: 10}\n"
                             "materials: {pane: {base_color: [0, 0, 0], specular_weight: 0, geometry_opacity: 0.3}}\n"
                             "shapes: {disc: {profile: [[0, 0], [40, 0]], segments: 64}}\n"
                             "objects: [{name: pane, shape: disc, material: pane}]\n";
    const Framebuffer fb = renderOne(yaml);
    const size_t centre = 4 * (8 * 16 + 8);
    EXPECT_NEAR(fb.rgba[centre + 3], 0.3f, 1e-5) << integrator << ": alpha is the opacity";
    EXPECT_NEAR(fb.rgba[centre], 0.0f, 1e-5) << integrator << ": a black cut-out, and no sky through it";
  }
}
