// Textures and the environment light: the texture coordinates' convention on a cylinder
// (blocks of colour at known (u, v)), the seam of a full sweep, mip filtering of a fine
// checker far away, placement (uv_scale, uv_offset, uv_rotation) and sRGB, normal and
// bump maps; the environment map as a furnace, a small bright patch's irradiance and
// its shadow, `rotation`; the same bits for any threads, tiles and instruction sets;
// the loader's and validate's errors, and a texture's bytes in the scene's hash.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <string>

#include "test_support.h"

#include "spindle/error.h"
#include "spindle/scene/scene_assets.h"
#include "spindle/image/image_size.h"
#include "spindle/scene/scene_loader.h"
#include "spindle/sequence/scene_check.h"
#include "spindle/trace/renderer.h"

using namespace spindle;
using spindle::test::sameBits;
using spindle::test::TempDir;

namespace {

/// A float image (PFM: OpenImageIO reads it; rows bottom to top in the file) of
/// width × height RGB pixels, pixel (x, y) from the top left given by `rgb`.
void writePfm(const std::filesystem::path& path, int width, int height, const std::function<glm::vec3(int, int)>& rgb) {
  std::ofstream out(path, std::ios::binary);
  out << "PF\n" << width << " " << height << "\n-1.0\n";
  for (int y = height - 1; y >= 0; --y)
    for (int x = 0; x < width; ++x) {
      const glm::vec3 c = rgb(x, y);
      out.write(reinterpret_cast<const char*>(&c[0]), 12);
    }
}

/// An 8-bit grey image (PGM), pixel (x, y) from the top left.
void writePgm(const std::filesystem::path& path, int width, int height, const std::function<int(int, int)>& grey) {
  std::ofstream out(path, std::ios::binary);
  out << "P5\n" << width << " " << height << "\n255\n";
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x) out.put(static_cast<char>(grey(x, y)));
}

Framebuffer render(const SceneDesc& scene, int threads = 0, int tile = 16, const std::string& isa = "auto") {
  RenderOptions options;
  options.threads = threads, options.tileSize = tile, options.shadingIsa = isa;
  return Renderer(scene, options).render(1);
}

glm::vec3 albedoAt(const Framebuffer& fb, int width, int x, int y) {
  const float* a = &fb.pass(Pass::Albedo)[3 * (static_cast<size_t>(y) * static_cast<size_t>(width) + static_cast<size_t>(x))];
  return {a[0], a[1], a[2]};
}
glm::vec3 rgbAt(const Framebuffer& fb, int width, int x, int y) {
  const float* a = &fb.rgba[4 * (static_cast<size_t>(y) * static_cast<size_t>(width) + static_cast<size_t>(x))];
  return {a[0], a[1], a[2]};
}

// Blocks of 16x16 texels, 3 across and 2 down, each its own colour.
const glm::vec3 kBlocks[2][3] = {{{0.9f, 0.1f, 0.1f}, {0.1f, 0.9f, 0.1f}, {0.1f, 0.1f, 0.9f}},
                                 {{0.9f, 0.9f, 0.1f}, {0.1f, 0.9f, 0.9f}, {0.9f, 0.1f, 0.9f}}};

}  // namespace

// u = sweep angle / sweep from +x counter-clockwise about +z, v = arc length / length
// from the profile's first point, the texture's (0, 0) its bottom-left corner: a
// cylinder seen from +y (φ = 90°, u = 0.25), −x (u = 0.5) and −y (u = 0.75), at
// heights in its lower and upper half, shows the block the convention names.
TEST(Textures, CylinderShowsTheBlockAtEachUv) {
  TempDir dir;
  writePfm(dir.path / "blocks.pfm", 48, 32, [](int x, int y) { return kBlocks[y / 16][x / 16]; });
  struct View {
    const char* position;
    int column;  // the texture's block column at the cylinder's middle
  };
  for (const View& view : {View{"[0, 10, 1]", 0}, View{"[-10, 0, 1]", 1}, View{"[0, -10, 1]", 2}}) {
    const std::string yaml = "render: {resolution: [32, 64], samples: 1, passes: [albedo]}\n"
                             "camera: {position: " + std::string(view.position) + ", look_at: [0, 0, 1], fov: 16}\n"
                             "materials: {m: {base_color: {texture: " + (dir.path / "blocks.pfm").string() + "}}}\n"
                             "shapes: {tube: {profile: [[1, 0], [1, 2]], segments: 256}}\n"
                             "objects: [{name: tube, shape: tube, material: m}]\n";
    const Framebuffer fb = render(loadSceneFromString(yaml, "cylinder.yaml"));
    // Rows 40 (z ≈ 0.7: v ≈ 0.35, the texture's bottom row of blocks) and 24 (z ≈ 1.3).
    const glm::vec3 low = albedoAt(fb, 32, 16, 40), high = albedoAt(fb, 32, 16, 24);
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(low[c], kBlocks[1][view.column][c], 1e-3) << view.position;
      EXPECT_NEAR(high[c], kBlocks[0][view.column][c], 1e-3) << view.position;
    }
  }
}

// A full sweep's seam (u = 0 and 1, facing +x): a texture periodic in u shows no crack
// or filter line there.
TEST(Textures, FullSweepSeamShowsNoLine) {
  TempDir dir;
  writePfm(dir.path / "wave.pfm", 256, 8, [](int x, int) {
    const float v = 0.5f + 0.4f * std::cos(2 * static_cast<float>(kPi) * (static_cast<float>(x) + 0.5f) / 256);
    return glm::vec3(v);
  });
  const std::string yaml = "render: {resolution: [64, 16], samples: 4, passes: [albedo]}\n"
                           "camera: {position: [6, 0, 1], look_at: [0, 0, 1], fov: 30}\n"
                           "materials: {m: {base_color: {texture: " + (dir.path / "wave.pfm").string() + "}}}\n"
                           "shapes: {tube: {profile: [[1, 0], [1, 2]], segments: 128}}\n"
                           "objects: [{name: tube, shape: tube, material: m}]\n";
  const Framebuffer fb = render(loadSceneFromString(yaml, "seam.yaml"));
  // The seam is between the middle columns (31 and 32); the texture there is 0.9 (cos 0).
  // A crack would be a step of the map's full range there, a filter line a dip towards
  // its mean 0.5: the seam's two sides agree, and the row is symmetric about it.
  EXPECT_NEAR(albedoAt(fb, 64, 32, 8).x, 0.9f, 0.01f);
  EXPECT_NEAR(albedoAt(fb, 64, 31, 8).x, 0.9f, 0.01f);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(albedoAt(fb, 64, 31 - k, 8).x, albedoAt(fb, 64, 32 + k, 8).x, 0.01f) << k;
}

// A checker of single texels far away averages to its mean (the mip levels), without
// moiré: at one sample per pixel, the distant ground's pixels stay near 0.5.
TEST(Textures, FineCheckerFarAwayAveragesToItsMean) {
  TempDir dir;
  writePfm(dir.path / "fine.pfm", 256, 256, [](int x, int y) { return glm::vec3(static_cast<float>((x + y) & 1)); });
  const std::string yaml = "render: {resolution: [128, 64], samples: 1, passes: [albedo]}\n"
                           "camera: {position: [0, 0, 2], look_at: [0, 40, 0], fov: 40}\n"
                           "materials: {floor: {base_color: {texture: " + (dir.path / "fine.pfm").string() + ", uv_scale: 0.5}}}\n"
                           "ground: {height: 0, material: floor}\n";
  const Framebuffer fb = render(loadSceneFromString(yaml, "fine.yaml"));
  // Rows 34..44: the ground 20 to 60 units away, where a pixel covers many texels.
  double sum = 0, worst = 0;
  int n = 0;
  for (int y = 34; y < 44; ++y)
    for (int x = 0; x < 128; ++x) {
      const double v = albedoAt(fb, 128, x, y).x;
      sum += v, ++n, worst = std::max(worst, std::abs(v - 0.5));
    }
  EXPECT_NEAR(sum / n, 0.5, 0.02);
  EXPECT_LT(worst, 0.15);  // (point sampling the texels gives 0 or 1)
}

// Placement: uv_offset shifts the lookup, uv_rotation turns it about (0, 0), uv_scale
// repeats it; the ground's (u, v) are world (x, y). And an 8-bit image is sRGB (auto).
TEST(Textures, PlacementAndColourSpaceOnTheGround) {
  TempDir dir;
  // Left half 0.2, right half 0.8 (8-bit: sRGB code values).
  writePgm(dir.path / "halves.pgm", 64, 64, [](int x, int) { return x < 32 ? 51 : 204; });
  auto groundAt = [&](const std::string& placement, double wx, double wy) {
    const std::string yaml = "render: {resolution: [16, 16], samples: 1, passes: [albedo]}\n"
                             "camera: {position: [" + std::to_string(wx) + ", " + std::to_string(wy) + ", 1], look_at: [" +
                             std::to_string(wx) + ", " + std::to_string(wy + 1e-3) + ", 0], fov: 5}\n"
                             "materials: {floor: {base_color: {texture: " + (dir.path / "halves.pgm").string() + placement + "}}}\n"
                             "ground: {height: 0, material: floor}\n";
    return albedoAt(render(loadSceneFromString(yaml, "ground.yaml")), 16, 8, 8).x;
  };
  const float dark = std::pow((51 / 255.0f + 0.055f) / 1.055f, 2.4f), light = std::pow((204 / 255.0f + 0.055f) / 1.055f, 2.4f);
  EXPECT_NEAR(groundAt("", 0.25, 0.5), dark, 2e-3);   // u = 0.25: the left half
  EXPECT_NEAR(groundAt("", 0.75, 0.5), light, 2e-3);
  EXPECT_NEAR(groundAt("", 1.25, 0.5), dark, 2e-3);   // periodic
  EXPECT_NEAR(groundAt(", uv_offset: [0.5, 0]", 0.25, 0.5), light, 2e-3);
  EXPECT_NEAR(groundAt(", uv_scale: [2, 1]", 0.375, 0.5), light, 2e-3);  // s = 0.75
  // Turned 90° counter-clockwise: s = -v, so at v = 0.25, s = -0.25 ≡ 0.75: the right half.
  EXPECT_NEAR(groundAt(", uv_rotation: 90", 0.1, 0.25), light, 2e-3);
  EXPECT_NEAR(groundAt(", colorspace: linear", 0.25, 0.5), 0.2f, 2e-3);
  EXPECT_NEAR(groundAt(", wrap: black", 1.25, 0.5), 0.0f, 2e-3);
}

// A normal map tilts the shading normal as it says (tangent space, +x along u): a flat
// ground lit from straight above by a directional light, its map tilting every normal
// by 45° about v, gives cos 45° of the untilted brightness. A bump map of a linear ramp
// in u tilts by atan(height · slope).
TEST(Textures, NormalAndBumpMapsTiltTheShading) {
  TempDir dir;
  const float c = 0.5f + 0.5f * std::sqrt(0.5f);
  writePfm(dir.path / "tilt.pfm", 8, 8, [&](int, int) { return glm::vec3(c, 0.5f, c); });
  writePfm(dir.path / "ramp.pfm", 64, 8, [](int x, int) { return glm::vec3((static_cast<float>(x) + 0.5f) / 64); });
  auto lit = [&](const std::string& map) {
    const std::string yaml = "render: {resolution: [16, 16], samples: 1}\n"
                             "camera: {position: [0.5, 0.5, 1], look_at: [0.5, 0.501, 0], fov: 5}\n"
                             "lights: [{type: directional, direction: [0, 0, -1], intensity: 3.14159265}]\n"
                             "background: [0, 0, 0]\n"
                             "materials: {floor: {base_color: [1, 1, 1], specular_weight: 0" + map + "}}\n"
                             "ground: {height: 0, material: floor}\n";
    return rgbAt(render(loadSceneFromString(yaml, "tilt.yaml")), 16, 8, 8).x;
  };
  const float flat = lit("");
  EXPECT_NEAR(flat, 1.0f, 1e-3);
  EXPECT_NEAR(lit(", normal_map: {texture: " + (dir.path / "tilt.pfm").string() + "}"), std::sqrt(0.5f), 5e-3);
  // Height 0.5 per unit of the map over one unit of u: slope 0.5, the normal tilted by atan 0.5.
  EXPECT_NEAR(lit(", bump: {texture: " + (dir.path / "ramp.pfm").string() + ", height: 0.5}"), std::cos(std::atan(0.5f)), 0.02);
}

namespace {

/// A map of width × height, black but for the pixels `patch` names, which are `L`.
void writePatchMap(const std::filesystem::path& path, int w, int h, const std::function<bool(int, int)>& patch, float L) {
  writePfm(path, w, h, [&](int x, int y) { return patch(x, y) ? glm::vec3(L) : glm::vec3(0); });
}

/// The irradiance on an upward surface from the patch pixels of a lat-long map of
/// w × h whose pixels are L: Σ L · ∫ cos θ dω over each pixel above the horizon.
double patchIrradiance(int w, int h, const std::function<bool(int, int)>& patch, double L) {
  double E = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      if (!patch(x, y)) continue;
      const double t0 = kPi * y / h, t1 = kPi * (y + 1) / h;
      if (t1 > kPi / 2) continue;
      E += L * (2 * kPi / w) * (std::sin(t1) * std::sin(t1) - std::sin(t0) * std::sin(t0)) / 2;
    }
  return E;
}

}  // namespace

// A constant map under `path` is the background of that colour: the same frame within
// noise.
TEST(Environment, ConstantMapIsTheBackgroundOfItsColour) {
  TempDir dir;
  writePfm(dir.path / "grey.pfm", 16, 8, [](int, int) { return glm::vec3(0.5f); });
  const std::string rest = "camera: {position: [0, -6, 3], look_at: [0, 0, 1], fov: 40}\n"
                           "materials: {clay: {base_color: [0.7, 0.6, 0.5]}}\n"
                           "shapes: {ball: {profile: " + spindle::test::sphereShape(24) + "}}\n"
                           "objects: [{name: ball, shape: ball, material: clay, translation: [0, 0, 1]}]\n"
                           "ground: {height: 0, material: clay}\n";
  const std::string settings = "render: {resolution: [48, 32], samples: 64, integrator: path, max_depth: 3}\n";
  const Framebuffer a = render(loadSceneFromString(settings + "background: [0.5, 0.5, 0.5]\n" + rest, "a.yaml"));
  const Framebuffer b = render(loadSceneFromString(settings + "environment: {file: " + (dir.path / "grey.pfm").string() + "}\n" + rest, "b.yaml"));
  double sa = 0, sb = 0;
  for (size_t i = 0; i < a.rgba.size(); i += 4) sa += a.rgba[i], sb += b.rgba[i];
  EXPECT_NEAR(sb / sa, 1.0, 0.01);
}

// A black map with one small bright patch 45° up: the lit ground is albedo/π times the
// patch's irradiance under both integrators, with little noise at 16 samples
// (importance sampling finds the patch); a ball's shadow falls away from the patch, and
// `rotation` turns the light with the map.
TEST(Environment, SmallPatchLightsTheGroundAndCastsAShadow) {
  TempDir dir;
  const int w = 64, h = 32;
  // Longitude 0 (+x: the map's centre columns), latitude 39° to 51° (rows 11 to 12).
  auto patch = [](int x, int y) { return x >= 31 && x <= 32 && y >= 11 && y <= 12; };
  writePatchMap(dir.path / "patch.pfm", w, h, patch, 200);
  const double expected = 0.5 / kPi * patchIrradiance(w, h, patch, 200);
  for (const char* integrator : {"direct", "path"}) {
    auto scene = [&](const std::string& extra) {
      return loadSceneFromString(std::string("render: {resolution: [64, 32], samples: 16, integrator: ") + integrator +
                                     ", max_depth: 1}\n"
                                     "camera: {position: [0, 0, 30], look_at: [0, 0, 0], up: [0, 1, 0], fov: 20}\n"
                                     "environment: {file: " + (dir.path / "patch.pfm").string() + ", samples: 4" + extra + "}\n"
                                     "materials: {floor: {base_color: [0.5, 0.5, 0.5], specular_weight: 0}}\n"
                                     "shapes: {ball: {profile: " + spindle::test::sphereShape(24) + "}}\n"
                                     "objects: [{name: ball, shape: ball, material: floor, translation: [0, 0, 1.2]}]\n"
                                     "ground: {height: 0, material: floor}\n",
                                 "patch.yaml");
    };
    const Framebuffer fb = render(scene(""));
    // Ground pixels on +x (towards the patch, lit) and -x (behind the ball, in shadow).
    // The camera looks down the z axis with +y up: image x grows with world x.
    double sum = 0, sum2 = 0;
    int n = 0;
    for (int y = 2; y < 30; ++y)
      for (int x = 50; x < 62; ++x) {
        const double v = rgbAt(fb, 64, x, y).x;
        sum += v, sum2 += v * v, ++n;
      }
    const double mean = sum / n, sd = std::sqrt(std::max(0.0, sum2 / n - mean * mean));
    EXPECT_NEAR(mean, expected, 0.03 * expected) << integrator;
    EXPECT_LT(sd, 0.05 * expected) << integrator;
    // The shadow: on the ground just past the ball from the patch (−x), dark.
    const float shadow = rgbAt(fb, 64, 24, 16).x, lit = rgbAt(fb, 64, 40, 16).x;
    EXPECT_LT(shadow, 0.2 * lit) << integrator;
    // Turned by 180°, the patch is towards −x: the shadow is on the other side.
    const Framebuffer turned = render(scene(", rotation: 180"));
    EXPECT_LT(rgbAt(turned, 64, 40, 16).x, 0.2 * rgbAt(turned, 64, 24, 16).x) << integrator;
  }
}

// Textures and the environment give the same bits for any thread count, tile size and
// kernel build.
TEST(Textures, SameBitsForAnyThreadsTilesAndIsas) {
  TempDir dir;
  writePfm(dir.path / "blocks.pfm", 48, 32, [](int x, int y) { return kBlocks[y / 16][x / 16]; });
  writePfm(dir.path / "rough.pfm", 32, 32, [](int x, int y) { return glm::vec3(0.1f + 0.8f * static_cast<float>((x / 8 + y / 8) & 1)); });
  writePfm(dir.path / "env.pfm", 32, 16, [](int x, int y) { return glm::vec3(0.2f + 0.1f * static_cast<float>(x % 3), 0.4f, y < 4 ? 5.0f : 0.3f); });
  for (const char* integrator : {"direct", "path"}) {
    const std::string yaml = std::string("render: {resolution: [40, 24], samples: 4, integrator: ") + integrator + "}\n"
                             "camera: {position: [5, -6, 4], look_at: [0, 0, 1], fov: 40}\n"
                             "environment: {file: " + (dir.path / "env.pfm").string() + ", rotation: 30}\n"
                             "materials: {m: {base_color: {texture: " + (dir.path / "blocks.pfm").string() + ", uv_scale: [2, 1]}, "
                             "specular_roughness: {texture: " + (dir.path / "rough.pfm").string() + "}, "
                             "bump: {texture: " + (dir.path / "rough.pfm").string() + ", height: 0.02}}}\n"
                             "shapes: {vase: {profile: [[0, 0], [1, 0], [1.3, 0.8], [0.6, 2]], smooth: true}}\n"
                             "objects: [{name: vase, shape: vase, material: m}]\n"
                             "ground: {height: 0, material: m}\n";
    const SceneDesc scene = loadSceneFromString(yaml, "same.yaml");
    const Framebuffer a = render(scene, 1, 16);
    EXPECT_TRUE(sameBits(a.rgba, render(scene, 2, 8).rgba)) << integrator;
    for (const std::string& isa : supportedShadingIsas())
      EXPECT_TRUE(sameBits(a.rgba, render(scene, 2, 16, isa).rgba)) << integrator << " " << isa;
  }
}

// The loader: a parameter's texture map with its keys; what takes no texture; mistakes.
TEST(Textures, LoaderReadsTextureMapsAndRejectsMistakes) {
  const SceneDesc s = loadSceneFromString(
      "camera: {position: [0, -5, 1], look_at: [0, 0, 0]}\n"
      "materials: {m: {base_color: {texture: wood.png, uv_scale: [2, 3], uv_offset: [0.5, 0], uv_rotation: 30, wrap: mirror, "
      "colorspace: srgb}, specular_roughness: {texture: r.exr}, normal_map: {texture: n.png, strength: 0.5}}}\n"
      "environment: {file: sky.exr, rotation: 90, intensity: 2, samples: 8}\n",
      "dir/scene.yaml");
  ASSERT_EQ(s.materials[0].textures.size(), 2u);
  const MaterialTexture& t = s.materials[0].textures[0];
  EXPECT_EQ(t.param, MaterialParam::BaseColor);
  EXPECT_EQ(t.texture.path, "wood.png");
  EXPECT_EQ(t.texture.uvScale, glm::dvec2(2, 3));
  EXPECT_EQ(t.texture.uvRotation, 30);
  EXPECT_EQ(t.texture.wrap, TextureWrap::Mirror);
  EXPECT_EQ(t.texture.colorspace, TextureColorspace::Srgb);
  EXPECT_EQ(t.texture.loc.line, 2);
  EXPECT_EQ(s.materials[0].textures[1].param, MaterialParam::SpecularRoughness);
  ASSERT_TRUE(s.materials[0].normalMap);
  EXPECT_EQ(s.materials[0].normalStrength, 0.5);
  EXPECT_TRUE(s.environment.enabled);
  EXPECT_EQ(s.environment.samples, 8);
  EXPECT_EQ(resolveAssetPath(s, "wood.png"), "dir/wood.png");
  EXPECT_EQ(resolveAssetPath(s, "/abs/wood.png"), "/abs/wood.png");
  // The first materials' keys take textures too, onto OpenPBR's parameters.
  const SceneDesc old = loadSceneFromString("camera: {position: [0, -5, 1], look_at: [0, 0, 0]}\nmaterials: {m: {color: {texture: a.png}, roughness: {texture: b.png}, specular: 0.5}}\n", "o.yaml");
  ASSERT_EQ(old.materials[0].textures.size(), 2u);
  EXPECT_EQ(old.materials[0].textures[0].param, MaterialParam::BaseColor);
  EXPECT_EQ(old.materials[0].textures[1].param, MaterialParam::SpecularRoughness);

  auto error = [](const std::string& yaml) {
    try {
      loadSceneFromString("camera: {position: [0, -5, 1], look_at: [0, 0, 0]}\n" + yaml, "bad.yaml");
    } catch (const SceneError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error("materials: {m: {base_color: {texture: a.png, uv_scal: 2}}}\n").find("did you mean 'uv_scale'"), std::string::npos);
  EXPECT_NE(error("materials: {m: {base_color: {file: a.png}}}\n").find("unknown key 'file'"), std::string::npos);
  EXPECT_NE(error("materials: {m: {emission_luminance: {texture: a.png}}}\n").find("takes a value, not a texture"), std::string::npos);
  EXPECT_NE(error("materials: {m: {geometry_opacity: {texture: a.png}}}\n").find("takes a value, not a texture"), std::string::npos);
  EXPECT_NE(error("materials: {m: {specular_roughness: {texture: a.png, colorspace: srgb}}}\n").find("srgb is for colours"), std::string::npos);
  EXPECT_NE(error("materials: {m: {base_color: {texture: a.png, wrap: repeat}}}\n").find("expected one of periodic clamp black mirror"),
            std::string::npos);
  EXPECT_NE(error("materials: {m: {base_color: {texture: a.png, uv_scale: 0}}}\n").find("uv_scale"), std::string::npos);
  EXPECT_NE(error("materials: {m: {normal_map: {texture: a.png}, bump: {texture: b.png}}}\n").find("give one"), std::string::npos);
  EXPECT_NE(error("background: [1, 1, 1]\nenvironment: {file: sky.exr}\n").find("give one or the other"), std::string::npos);
  EXPECT_EQ(error("environment: {file: sky.exr, samples: 0}\n").rfind("bad.yaml:2:", 0), 0u);
}

// A missing texture is an error at its key (exit 2) when the scene's files are hashed
// and at validate; a texture of channels its parameter cannot take, too; a changed
// texture changes the scene's hash.
TEST(Textures, MissingOrWrongTexturesAreSceneErrorsAndBytesCount) {
  TempDir dir;
  const std::string scenePath = (dir.path / "scene.yaml").string();
  auto sceneWith = [&](const std::string& materials) {
    std::ofstream(scenePath) << "camera: {position: [0, -5, 1], look_at: [0, 0, 0]}\noutput: " << (dir.path / "f_#.png").string() << "\nmaterials: {" << materials << "}\n"
                             << "shapes: {s: {profile: [[1, 0], [1, 1]]}}\nobjects: [{name: o, shape: s, material: m}]\n";
    return loadSceneFile(scenePath);
  };
  SceneDesc s = sceneWith("m: {base_color: {texture: missing.png}}");
  try {
    hashSceneAssets(s);
    FAIL() << "no error";
  } catch (const SceneError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(scenePath + ":3:", 0), 0u) << e.what();
    EXPECT_NE(std::string(e.what()).find("missing.png"), std::string::npos);
  }
  // One channel for a normal map.
  writePgm(dir.path / "grey.pgm", 4, 4, [](int, int) { return 128; });
  s = sceneWith("m: {normal_map: {texture: grey.pgm}}");
  hashSceneAssets(s);
  try {
    checkSceneImages(s, s.frames.frames);
    FAIL() << "no error";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("a normal map needs 3"), std::string::npos) << e.what();
  }
  // Not an image at all.
  std::ofstream(dir.path / "text.png") << "not a png";
  s = sceneWith("m: {base_color: {texture: text.png}}");
  hashSceneAssets(s);
  EXPECT_THROW(checkSceneImages(s, s.frames.frames), SceneError);
  // The bytes count: the same scene text, another texture, another hash.
  writePgm(dir.path / "a.pgm", 4, 4, [](int, int) { return 10; });
  s = sceneWith("m: {base_color: {texture: a.pgm}}");
  hashSceneAssets(s);
  checkSceneImages(s, s.frames.frames);
  const std::uint64_t before = s.contentHash;
  writePgm(dir.path / "a.pgm", 4, 4, [](int, int) { return 11; });
  s = sceneWith("m: {base_color: {texture: a.pgm}}");
  hashSceneAssets(s);
  EXPECT_NE(s.contentHash, before);
}

// The memory estimate reads images' sizes from their headers, without OpenImageIO.
TEST(Textures, ImageSizesFromHeaders) {
  ImageSize s;
  ASSERT_TRUE(readImageSize(std::string(SPINDLE_SOURCE_DIR) + "/scenes/textures/glaze.png", s));
  EXPECT_EQ(s.width, 512);
  EXPECT_EQ(s.height, 256);
  EXPECT_EQ(s.channels, 3);
  ASSERT_TRUE(readImageSize(std::string(SPINDLE_SOURCE_DIR) + "/scenes/textures/glaze_roughness.png", s));
  EXPECT_EQ(s.channels, 1);
  ASSERT_TRUE(readImageSize(std::string(SPINDLE_SOURCE_DIR) + "/scenes/textures/studio.exr", s));
  EXPECT_EQ(s.width, 512);
  EXPECT_EQ(s.height, 256);
  EXPECT_EQ(s.channels, 3);
  TempDir dir;
  writePfm(dir.path / "a.pfm", 7, 5, [](int, int) { return glm::vec3(0); });
  ASSERT_TRUE(readImageSize((dir.path / "a.pfm").string(), s));
  EXPECT_EQ(s.width, 7);
  EXPECT_EQ(s.height, 5);
  EXPECT_EQ(s.channels, 3);
  writePgm(dir.path / "b.pgm", 3, 2, [](int, int) { return 0; });
  ASSERT_TRUE(readImageSize((dir.path / "b.pgm").string(), s));
  EXPECT_EQ(s.width, 3);
  EXPECT_EQ(s.channels, 1);
  std::ofstream(dir.path / "c.jpg") << "not a header this reads";
  EXPECT_FALSE(readImageSize((dir.path / "c.jpg").string(), s));
  EXPECT_FALSE(readImageSize((dir.path / "missing.png").string(), s));
}
