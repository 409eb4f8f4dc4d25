// render.color: an OpenColorIO config's display, view and look for PNG (through the
// image module), the working space's name in EXR, and every wrong name an error at its
// key. The config is written here: a scene-linear space, an sRGB display with a view by
// the sRGB curve and one by a 2.2 power, and a look that halves the light.
#include <cmath>
#include <fstream>

#include <gtest/gtest.h>

#include "sequence/frame_metadata.h"
#include "spindle/image/image_io.h"
#include "spindle/support/atomic_file.h"
#include "test_support.h"

using namespace spindle;

namespace {

const char* kConfig = R"(ocio_profile_version: 2
search_path: ""
roles: {default: lin_rec709, scene_linear: lin_rec709, reference: lin_rec709}
file_rules:
  - !<Rule> {name: Default, colorspace: lin_rec709}
displays:
  sRGB:
    - !<View> {name: Standard, colorspace: srgb_display}
    - !<View> {name: Gamma22, colorspace: g22_display}
active_displays: []
active_views: []
looks:
  - !<Look> {name: dim, process_space: lin_rec709, transform: !<CDLTransform> {slope: [0.5, 0.5, 0.5]}}
colorspaces:
  - !<ColorSpace> {name: lin_rec709, family: linear, isdata: false}
  - !<ColorSpace>
    name: srgb_display
    from_reference: !<ExponentWithLinearTransform> {gamma: 2.4, offset: 0.055, direction: inverse}
  - !<ColorSpace>
    name: g22_display
    from_reference: !<ExponentTransform> {value: 2.2, direction: inverse}
)";

std::string scene(const std::string& color) {
  return R"(render: {resolution: [48, 32], samples: 4, )" + color + R"(}
camera: {position: [0, -8, 2], look_at: [0, 0, 0.8], fov: 40}
lights: [{type: point, position: [3, -4, 5], intensity: 60}]
shapes: {ball: {profile: [[0, 0], [0.5, 0.15], [0.6, 0.6], [0.5, 1.05], [0, 1.2]]}}
objects: [{name: a, shape: ball}]
)";
}

struct Rendered {
  Framebuffer fb;
  ImageData png;
};

Rendered renderPng(SceneDesc s, const test::TempDir& dir, const std::string& name) {
  checkColorSettings(s);
  Rendered r{Renderer(s, RenderOptions{}).render(1), {}};
  const std::string path = (dir.path / name).string();
  writeAtomically(path, [&](const std::string& tmp) { writeImage(tmp, ImageFormat::Png, r.fb, s.render, frameMetadata(s, 1)); });
  r.png = readImage(path);
  return r;
}

}  // namespace

TEST(ColorManagement, DisplayViewAndLookShapeThePng) {
  test::TempDir dir;
  const std::string config = (dir.path / "test.ocio").string();
  std::ofstream(config) << kConfig;
  const Rendered plain = renderPng(loadSceneFromString(scene(""), "plain.yaml"), dir, "plain.png");
  const Rendered standard = renderPng(loadSceneFromString(scene("color: {config: " + config + ", view: Standard}"), "s.yaml"), dir, "s.png");
  const Rendered gamma = renderPng(loadSceneFromString(scene("color: {config: " + config + ", view: Gamma22}"), "g.yaml"), dir, "g.png");
  const Rendered dim = renderPng(loadSceneFromString(scene("color: {config: " + config + ", look: dim}"), "d.yaml"), dir, "d.png");
  // The Standard view is the sRGB curve: Spindle's own PNG, code for code.
  EXPECT_TRUE(test::sameBits(plain.png.pixels, standard.png.pixels));
  // Gamma22 and the look, against the linear values: code = round(255 · v^(1/2.2)), and
  // the sRGB curve of half the light.
  int checked = 0;
  for (size_t p = 0; p < plain.fb.pixelCount(); ++p)
    for (int c = 0; c < 3; ++c) {
      const float v = std::clamp(plain.fb.rgba[4 * p + static_cast<size_t>(c)], 0.0f, 1.0f);
      const int x = static_cast<int>(p % 48), y = static_cast<int>(p / 48);
      EXPECT_NEAR(gamma.png.at(x, y, c) * 255, std::pow(v, 1 / 2.2f) * 255, 0.6) << p;
      EXPECT_NEAR(dim.png.at(x, y, c) * 255, linearToSrgb(v * 0.5f) * 255, 0.6) << p;
      checked += v > 0.05f;
    }
  EXPECT_GT(checked, 100);
}

TEST(ColorManagement, TheWorkingSpaceIsNamedInTheExr) {
  test::TempDir dir;
  const std::string config = (dir.path / "test.ocio").string();
  std::ofstream(config) << kConfig;
  SceneDesc s = loadSceneFromString(scene("color: {config: " + config + "}"), "s.yaml");
  EXPECT_EQ(s.render.color.workingSpace, "");
  checkColorSettings(s);
  EXPECT_EQ(s.render.color.workingSpace, "lin_rec709") << "the config's scene_linear role";
  const Framebuffer fb = Renderer(s, RenderOptions{}).render(1);
  const std::string path = (dir.path / "a.exr").string();
  writeAtomically(path, [&](const std::string& tmp) { writeImage(tmp, ImageFormat::Exr, fb, s.render, frameMetadata(s, 1)); });
  const ImageData exr = readImage(path);
  EXPECT_EQ(exr.attributes.at("oiio:ColorSpace"), "lin_rec709");
  EXPECT_EQ(exr.attributes.count("colorInteropID"), 0u) << "a config's own name is no interop id";
}

TEST(ColorManagement, WrongNamesAreErrorsAtTheirKey) {
  test::TempDir dir;
  const std::string config = (dir.path / "test.ocio").string();
  std::ofstream(config) << kConfig;
  auto error = [&](const std::string& color) {
    try {
      SceneDesc s = loadSceneFromString(scene("color: " + color), "bad.yaml");
      checkColorSettings(s);
    } catch (const SceneError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string c = "{config: " + config;
  EXPECT_NE(error(c + ", view: Nope}").find("view: 'Nope' is not a view of display 'sRGB' (it has Standard, Gamma22)"), std::string::npos);
  EXPECT_NE(error(c + ", display: P3}").find("display: 'P3' is not a display"), std::string::npos);
  EXPECT_NE(error(c + ", look: bright}").find("look: 'bright' is not a look"), std::string::npos);
  EXPECT_NE(error(c + ", working_space: ACEScg}").find("bad.yaml:1:"), std::string::npos);
  EXPECT_NE(error(c + ", working_space: ACEScg}").find("working_space: 'ACEScg' is not a colour space"), std::string::npos);
  EXPECT_NE(error("{config: " + (dir.path / "missing.ocio").string() + "}").find("render color config"), std::string::npos);
  EXPECT_NE(error("{view: Standard}").find("needs an OpenColorIO config"), std::string::npos);
  EXPECT_NE(error("{working_space: ACEScg}").find("needs an OpenColorIO config"), std::string::npos);
  EXPECT_EQ(error("{working_space: lin_rec709_scene}"), "no error");
  EXPECT_EQ(error(c + ", view: Gamma22, look: dim}"), "no error");
}
