// The loader from strings: a valid scene, and each kind of error at its line:col.
#include <gtest/gtest.h>

#include "spindle/animation/animation.h"
#include "scene/yaml_document.h"
#include "spindle/scene/scene_loader.h"
#include "spindle/support/constants.h"

using namespace spindle;

namespace {
const char* kValid = R"(fps: 24
frames: 1-48
output: out/seed_torus_####.exr
render: {resolution: [640, 360], samples: 16, seed: 0}
camera: {position: [9, -12, 7], look_at: [0, 0, 1.5], up: [0, 0, 1], fov: 35}
lights:   [{type: point, position: [6, -4, 12], intensity: 400, color: [1, 1, 1]}]
materials: {clay: {color: [0.8, 0.75, 0.7]}}
shapes:
  diamond: {profile: [[1, 2], [2, 1], [3, 2], [2, 3]], closed: true, sweep: 360, segments: 64}
objects:
  - name: torus
    shape: diamond
    material: clay
    rotation:
      interpolation: slerp
      keys:
        - {frame: 1, axis: [1, 1, 0], angle: 0}
        - {frame: 48, axis: [1, 1, 0], angle: 150}
    translation: {keys: [{frame: 1, value: [0, 0, 0]}]}
    scale: {keys: [{frame: 1, value: [1, 1, 1]}]}
)";

/// Loads `text` and returns the error message, or "" when it loads.
std::string errorOf(const std::string& text) {
  try {
    loadSceneFromString(text, "s.yaml");
  } catch (const SceneError& e) {
    return e.what();
  }
  return "";
}

std::string withObject(const std::string& objectBody) {
  return std::string(R"(camera: {position: [0, -5, 0], look_at: [0, 0, 0]}
shapes: {s: {profile: [[1, 0], [1, 1]]}}
objects:
  - name: o
    shape: s
)") + objectBody;
}
}  // namespace

TEST(SceneLoader, LoadsAFullScene) {
  const SceneDesc s = loadSceneFromString(kValid, "s.yaml");
  EXPECT_EQ(s.fps, 24);
  EXPECT_EQ(s.frames.frames.size(), 48u);
  EXPECT_EQ(s.output, "out/seed_torus_####.exr");
  EXPECT_EQ(s.render.width, 640);
  EXPECT_EQ(s.render.height, 360);
  EXPECT_EQ(evaluateScalar(s.camera.fov, 0), 35);
  ASSERT_EQ(s.lights.size(), 1u);
  EXPECT_EQ(s.lights[0].intensity, 400);
  ASSERT_EQ(s.shapes.size(), 1u);
  EXPECT_EQ(s.shapes[0].profile.size(), 4u);
  EXPECT_TRUE(s.shapes[0].closed);
  EXPECT_EQ(s.shapes[0].segments, 64);
  ASSERT_EQ(s.objects.size(), 1u);
  const ObjectDesc& o = s.objects[0];
  EXPECT_EQ(o.name, "torus");
  ASSERT_EQ(o.rotation.keys.size(), 2u);
  // frame 48 is at (48 - 1) / 24 s.
  EXPECT_DOUBLE_EQ(o.rotation.keys[1].time, 47.0 / 24);
  EXPECT_EQ(o.rotation.keys[0].loc.line, 17);
  EXPECT_NEAR(o.rotation.keys[1].q.w, std::cos(75 * kPi / 180), 1e-15);
}

TEST(SceneLoader, UnknownKeyWithSuggestion) {
  const std::string e = errorOf(withObject("    rotaton: {axis: [0, 0, 1], angle: 5}\n"));
  EXPECT_NE(e.find("s.yaml:6:5: unknown key 'rotaton'"), std::string::npos) << e;
  EXPECT_NE(e.find("did you mean 'rotation'"), std::string::npos) << e;
  EXPECT_NE(errorOf("camera: {position: [0, -5, 0], look_at: [0, 0, 0], fvo: 3}\n").find("s.yaml:1:52: unknown key 'fvo'"),
            std::string::npos);
}

TEST(SceneLoader, WrongTypes) {
  EXPECT_NE(errorOf("fps: fast\ncamera: {position: [0, -5, 0], look_at: [0, 0, 0]}\n").find("s.yaml:1:6: fps: expected a number"),
            std::string::npos);
  EXPECT_NE(errorOf("camera: {position: [0, -5], look_at: [0, 0, 0]}\n").find("s.yaml:1:20: camera position: expected a list of 3 numbers"),
            std::string::npos);
  EXPECT_NE(errorOf("camera: {position: [0, -5, 0], look_at: [0, 0, 0], fov: \"35\"}\n").find("1:57: camera fov: expected a number"),
            std::string::npos);
  EXPECT_NE(errorOf(withObject("    translation: [0, 0, yes]\n")).find("s.yaml:6:25: object 'o' translation: expected a number, got 'yes'"), std::string::npos);
}

TEST(SceneLoader, MissingFields) {
  EXPECT_NE(errorOf("fps: 24\n").find("s.yaml:1:1: scene: missing required key 'camera'"), std::string::npos);
  EXPECT_NE(errorOf("camera: {position: [1, 2, 3]}\n").find("s.yaml:1:9: camera: missing 'look_at'"), std::string::npos);
  EXPECT_NE(errorOf(withObject("    rotation: {keys: [{axis: [0, 0, 1], angle: 3}]}\n")).find("6:23: object 'o' rotation key 1: missing 'frame'"),
            std::string::npos);
}

TEST(SceneLoader, UnsortedKeys) {
  const std::string e = errorOf(withObject(
      "    translation:\n      keys:\n        - {frame: 5, value: [0, 0, 0]}\n        - {frame: 3, value: [1, 0, 0]}\n"));
  EXPECT_NE(e.find("s.yaml:9:11: object 'o' translation key 2: keys must be in strictly increasing"), std::string::npos) << e;
}

TEST(SceneLoader, NonFiniteNumbers) {
  for (const char* v : {".nan", ".inf", "-.inf", "nan", "inf", "1e999"}) {
    const std::string e = errorOf(std::string("camera: {position: [0, -5, 0], look_at: [0, 0, 0], fov: ") + v + "}\n");
    EXPECT_NE(e.find("s.yaml:1:57: camera fov:"), std::string::npos) << v << " -> " << e;
  }
}

TEST(SceneLoader, TwoOrientationForms) {
  const std::string e = errorOf(withObject("    rotation: {quaternion: [1, 0, 0, 0], euler: [0, 0, 0]}\n"));
  EXPECT_NE(e.find("s.yaml:6:49: object 'o' rotation: more than one orientation form"), std::string::npos) << e;
}

TEST(SceneLoader, ZeroQuaternionAndAxis) {
  EXPECT_NE(errorOf(withObject("    rotation: {quaternion: [0, 0, 0, 0]}\n")).find("6:28: object 'o' rotation quaternion: must not be zero"),
            std::string::npos);
  EXPECT_NE(errorOf(withObject("    rotation: {axis: [0, 0, 0], angle: 4}\n")).find("6:22: object 'o' rotation axis: must not be the zero vector"),
            std::string::npos);
}

TEST(SceneLoader, AliasesAndAnchorsRejected) {
  const std::string e = errorOf("camera: &c {position: [0, -5, 0], look_at: [0, 0, 0]}\nfps: 24\n");
  EXPECT_NE(e.find("s.yaml:1:9: anchors"), std::string::npos) << e;
  const std::string billion = "a: &a [1, 1, 1]\nb: &b [*a, *a, *a]\nc: [*b, *b]\n";
  EXPECT_NE(errorOf(billion).find("anchors"), std::string::npos);
}

TEST(SceneLoader, NestingAndSizeCaps) {
  std::string deep = "camera: ";
  for (int i = 0; i < 100; ++i) deep += "[";
  for (int i = 0; i < 100; ++i) deep += "]";
  EXPECT_NE(errorOf(deep + "\n").find("nesting deeper than 32 levels"), std::string::npos);
  // The node limit at a small value (the default's 8 M nodes take seconds to parse).
  std::string big = "objects: [";
  for (int i = 0; i < 1100; ++i) big += "1,";
  big += "1]\n";
  try {
    parseYaml(big, "s.yaml", YamlLimits{256u << 20, 32, 1000});
    ADD_FAILURE() << "1,102 nodes passed a limit of 1,000";
  } catch (const SceneError& e) {
    EXPECT_NE(std::string(e.what()).find("more than 1000 YAML nodes, the limit of a scene file"), std::string::npos) << e.what();
  }
  EXPECT_EQ(YamlLimits{}.maxNodes, 8'000'000u);  // scenes/README.md, "Limits"
  EXPECT_EQ(YamlLimits{}.maxBytes, 256u << 20);
  EXPECT_EQ(errorOf(big).find("too large"), std::string::npos);  // far under the default
}

TEST(SceneLoader, SyntaxErrorHasPosition) {
  const std::string e = errorOf("camera: {position: [0, -5, 0]\nfps: 3\n");
  EXPECT_NE(e.find("s.yaml:"), std::string::npos);
  EXPECT_NE(e.find("YAML syntax error"), std::string::npos) << e;
}

// yaml-cpp reads an unclosed '{' or '[' at the top as a complex key; the syntax error
// is what the user needs to hear, and a real complex key is still named as such.
TEST(SceneLoader, UnclosedFlowIsASyntaxError) {
  EXPECT_NE(errorOf("{\"fps\": 24, ").find("s.yaml:1:1: YAML syntax error: end of map flow not found"), std::string::npos);
  EXPECT_NE(errorOf("[1, 2").find("YAML syntax error: end of sequence flow not found"), std::string::npos);
  EXPECT_NE(errorOf("frames:\n  [1, 2]: 3\n").find("s.yaml:2:3: map keys must be plain names"), std::string::npos);
}

TEST(SceneLoader, LensSettings) {
  EXPECT_NE(errorOf("camera: {position: [0, -5, 0], look_at: [0, 0, 0], aperture_radius: -1}\n").find("camera aperture_radius: -1 is out of range"),
            std::string::npos);
  EXPECT_NE(errorOf("camera: {position: [0, -5, 0], look_at: [0, 0, 0], focus_distance: 0}\n").find("camera focus_distance: 0 is out of range"),
            std::string::npos);
  EXPECT_NE(errorOf("camera: {position: [0, -5, 0], orientation: {axis: [0, 0, 1], angle: 0}, aperture_radius: 0.1}\n")
                .find("s.yaml:1:91: camera: an 'orientation' camera with an aperture needs 'focus_distance'"),
            std::string::npos)
      << errorOf("camera: {position: [0, -5, 0], orientation: {axis: [0, 0, 1], angle: 0}, aperture_radius: 0.1}\n");
}

TEST(SceneLoader, CameraTracksAndMotionBlur) {
  const std::string cam = "camera: {position: [0, -5, 0], look_at: [0, 0, 0], ";
  const SceneDesc s = loadSceneFromString(
      "render: {motion_blur: {shutter: 0.5, position: end}, passes: [motion]}\n" + cam +
          "fov: {interpolation: catmull-rom, keys: [{frame: 1, value: 40}, {frame: 25, value: 20}]}, "
          "aperture_radius: {keys: [{frame: 1, value: 0}, {frame: 2, value: 0.5}]}, focus_distance: {interpolation: step, keys: [{frame: 1, value: 3}, {frame: 3, value: 6}]}, "
          "up: {keys: [{frame: 1, value: [0, 0, 1]}, {frame: 9, value: [1, 0, 1]}]}}\n",
      "s.yaml");
  ASSERT_TRUE(s.render.motionBlur);
  EXPECT_EQ(s.render.motionBlur->shutter, 0.5);
  EXPECT_EQ(s.render.motionBlur->openAt(10), 9.5);
  EXPECT_TRUE(s.render.passes.has(Pass::Motion));
  EXPECT_EQ(evaluateScalar(s.camera.fov, s.timeOfFrame(25)), 20);
  EXPECT_EQ(evaluateScalar(s.camera.apertureRadius, s.timeOfFrame(1.5)), 0.25);
  EXPECT_EQ(evaluateScalar(*s.camera.focusDistance, s.timeOfFrame(2.9)), 3);
  EXPECT_EQ(s.camera.up.keys.size(), 2u);
  EXPECT_NE(errorOf("render: {motion_blur: {shutter: 0}}\n" + cam + "}\n").find("s.yaml:1:33: render motion_blur shutter (frames): 0 is out of range (0, 2]"),
            std::string::npos)
      << errorOf("render: {motion_blur: {shutter: 0}}\n" + cam + "}\n");
  EXPECT_NE(errorOf("render: {motion_blur: {shutter: 2.5}}\n" + cam + "}\n").find("out of range"), std::string::npos);
  EXPECT_NE(errorOf("render: {motion_blur: {position: middle}}\n" + cam + "}\n").find("s.yaml:1:34: render motion_blur position: expected one of center start end"), std::string::npos);
  EXPECT_NE(errorOf("render: {motion_blur: {shutter: 1, open: 2}}\n" + cam + "}\n").find("open"), std::string::npos);
  EXPECT_NE(errorOf(cam + "fov: {keys: [{frame: 1, value: 40}, {frame: 2, value: 190}]}}\n").find("camera fov key 2 value: 190 is out of range"),
            std::string::npos);
  EXPECT_NE(errorOf(cam + "up: {keys: [{frame: 1, value: [0, 0, 0]}]}}\n").find("camera up key: must not be zero"), std::string::npos);
  EXPECT_NE(errorOf(cam + "focus_distance: {keys: [{frame: 2, value: 1}, {frame: 1, value: 2}]}}\n").find("strictly increasing"),
            std::string::npos);
}

TEST(SceneLoader, DuplicateKeys) {
  EXPECT_NE(errorOf("fps: 24\nfps: 25\n").find("s.yaml:2:1: duplicate key 'fps'"), std::string::npos);
}

TEST(SceneLoader, RangesAndReferences) {
  EXPECT_NE(errorOf("camera: {position: [0, -5, 0], look_at: [0, 0, 0], fov: 200}\n").find("out of range"), std::string::npos);
  EXPECT_NE(errorOf(withObject("    material: steel\n")).find("6:15: object 'o' material: no such name 'steel'"), std::string::npos);
  EXPECT_NE(errorOf("frames: 1-x\ncamera: {position: [0, -5, 0], look_at: [0, 0, 0]}\n").find("s.yaml:1:9: frames:"), std::string::npos);
  EXPECT_NE(errorOf("camera: {position: [0, 0, 0], look_at: [0, 0, 0]}\n").find("look_at must differ"), std::string::npos);
}

TEST(SceneLoader, InvalidProfiles) {
  auto shape = [](const std::string& body) {
    return errorOf("camera: {position: [0, -5, 0], look_at: [0, 0, 0]}\nshapes:\n  s: " + body + "\n");
  };
  EXPECT_NE(shape("{profile: [[1, 0], [-1, 1]]}").find("s.yaml:3:25: shape 's' profile point 2: r must be >= 0"), std::string::npos);
  EXPECT_NE(shape("{profile: [[1, 0]]}").find("needs at least 2 points"), std::string::npos);
  EXPECT_NE(shape("{profile: [[1, 0], [1, 0]]}").find("zero-length segment"), std::string::npos);
  EXPECT_NE(shape("{profile: [[1, 0], [3, 2], [3, 0], [1, 1]], closed: true}").find("3:16: shape 's' profile: the closed profile intersects itself"),
            std::string::npos);
  EXPECT_NE(shape("{profile: [[1, 0], [2, 0], [3, 0]], closed: true}").find("encloses no area"), std::string::npos);
  EXPECT_NE(shape("{profile: [[1, 0], [2, 0]], sweep: 0}").find("sweep"), std::string::npos);
}

TEST(SceneLoader, EulerInterpolationNeedsEulerKeys) {
  const std::string e = errorOf(withObject(
      "    rotation:\n      interpolation: euler\n      keys:\n        - {frame: 1, euler: [0, 0, 0]}\n        - {frame: 9, axis: [0, 0, 1], angle: 4}\n"));
  EXPECT_NE(e.find("s.yaml:10:11:"), std::string::npos) << e;
  EXPECT_NE(e.find("needs every key in euler form"), std::string::npos) << e;
}

TEST(SceneLoader, MissingFileIsInputError) {
  EXPECT_THROW(loadSceneFile("/nonexistent/scene.yaml"), InputError);
}

TEST(SceneLoader, OrientationForms) {
  const SceneDesc s = loadSceneFromString(withObject(R"(    rotation:
      keys:
        - {frame: 1, quaternion: [2, 0, 0, 0]}
        - {frame: 2, euler: [90, 0, 0], order: zyx}
        - {time: 1.5, reflections: [[1, 0, 0], [0, 1, 0]]}
)"), "s.yaml");
  const auto& k = s.objects[0].rotation.keys;
  ASSERT_EQ(k.size(), 3u);
  EXPECT_EQ(k[0].q.w, 1);  // normalised on load
  EXPECT_NEAR(k[1].q.z, std::sqrt(0.5), 1e-15);  // zyx: first angle about z
  // Reflect in x=0 then y=0: a half turn about z; q = n2 n1 = j i = -k.
  EXPECT_NEAR(std::abs(k[2].q.z), 1, 1e-15);
  EXPECT_EQ(k[2].time, 1.5);
}

TEST(SceneLoader, RenderOutputSettings) {
  const SceneDesc s = loadSceneFromString(
      "render: {passes: [depth, id], exr: {pixel_type: float, compression: piz}, png: {bit_depth: 16, alpha: false}}\n"
      "camera: {position: [0, -5, 0], look_at: [0, 0, 0]}\n",
      "s.yaml");
  EXPECT_TRUE(s.render.passes.has(Pass::Depth));
  EXPECT_TRUE(s.render.passes.has(Pass::Id));
  EXPECT_FALSE(s.render.passes.has(Pass::Normal));
  EXPECT_EQ(s.render.exrPixelType, ExrPixelType::Float);
  EXPECT_EQ(s.render.exrCompression, "piz");
  EXPECT_EQ(s.render.pngBitDepth, 16);
  EXPECT_FALSE(s.render.pngAlpha);
  EXPECT_NE(errorOf("render: {png: {alpha: maybe}}\ncamera: {position: [0, -5, 0], look_at: [0, 0, 0]}\n").find("1:23: render png alpha: expected true or false"),
            std::string::npos);
  EXPECT_EQ(s.render.exrZipLevel, 0);
  const std::string camera = "camera: {position: [0, -5, 0], look_at: [0, 0, 0]}\n";
  EXPECT_EQ(loadSceneFromString("render: {exr: {compression: zips, zip_level: 1}}\n" + camera, "z.yaml").render.exrZipLevel, 1);
  EXPECT_NE(errorOf("render: {exr: {zip_level: 0}}\n" + camera).find("1:27: render exr zip_level"), std::string::npos);
  EXPECT_NE(errorOf("render: {exr: {compression: dwab, zip_level: 3}}\n" + camera).find("not for dwab"), std::string::npos);
  EXPECT_EQ(loadSceneFromString("render: {exr: {compression: pxr24, zip_level: 3}}\n" + camera, "x.yaml").render.exrZipLevel, 3);
  EXPECT_NE(errorOf("render: {exr: {compression: piz, zip_level: 3}}\n" + camera).find("or the data part of parts: multi (here compression piz in one part)"),
            std::string::npos);
}

// Huge components: scaled by the largest before they are squared, so a quaternion or an
// axis of 1e200s is the same rotation as the one of 1s (glm::length overflows to inf).
TEST(SceneLoader, HugeQuaternionsAndAxesAreTheirDirections) {
  auto rotationOf = [](const std::string& body) {
    return loadSceneFromString(withObject(body), "s.yaml").objects[0].rotation.keys[0].q;
  };
  const glm::dquat q = rotationOf("    rotation: {quaternion: [1e200, 1e200, 0, 0]}\n");
  const glm::dquat q1 = rotationOf("    rotation: {quaternion: [1, 1, 0, 0]}\n");
  EXPECT_NEAR(q.w, q1.w, 1e-15);
  EXPECT_NEAR(q.x, q1.x, 1e-15);
  EXPECT_EQ(q.y, 0);
  EXPECT_EQ(q.z, 0);
  EXPECT_NEAR(q.w, std::sqrt(0.5), 1e-15);
  const glm::dquat a = rotationOf("    rotation: {axis: [1e200, 1e200, 0], angle: 90}\n");
  const glm::dquat a1 = rotationOf("    rotation: {axis: [1, 1, 0], angle: 90}\n");
  EXPECT_NEAR(a.w, a1.w, 1e-15);
  EXPECT_NEAR(a.x, a1.x, 1e-15);
  EXPECT_NEAR(a.y, a1.y, 1e-15);
  EXPECT_EQ(a.z, 0);
  EXPECT_NEAR(glm::length(a), 1, 1e-15);
  EXPECT_NE(errorOf(withObject("    rotation: {quaternion: [1e-200, 0, 1e-200, 0]}\n")), "");  // below 1e-12: zero, as before
  EXPECT_NE(errorOf(withObject("    rotation: {quaternion: [0, 0, 0, 0]}\n")).find("quaternion: must not be zero"), std::string::npos);
}

// Sweeps that make no surface are errors at the key at fault.
TEST(SceneLoader, DegenerateSweeps) {
  auto scene = [](const std::string& shape) {
    return "camera: {position: [0, -5, 0], look_at: [0, 0, 0]}\nshapes: {s: " + shape + "}\nobjects: [{name: o, shape: s}]\n";
  };
  for (const char* n : {"1", "2"})
    EXPECT_NE(errorOf(scene(std::string("{profile: [[1, 0], [1, 1]], segments: ") + n + "}")).find("segments: a full sweep needs at least 3"),
              std::string::npos);
  EXPECT_EQ(errorOf(scene("{profile: [[1, 0], [1, 1]], segments: 3}")), "");
  EXPECT_EQ(errorOf(scene("{profile: [[1, 0], [1, 1]], sweep: 90, segments: 1}")), "");  // a partial sweep: one is a face
  EXPECT_NE(errorOf(scene("{profile: [[0, 0], [0, 1]]}")).find("s.yaml:2:23: shape 's' profile: every point lies on the axis"),
            std::string::npos);
}

// A mesh beyond the budget is refused from its profile, tolerance and segments before
// anything is meshed; the budget can be raised (--max-triangles).
TEST(SceneLoader, MeshBudget) {
  const std::string vase =
      "camera: {position: [0, -5, 0], look_at: [0, 0, 0]}\n"
      "shapes: {v: {profile: [[0, 0], [0.9, 0.05], [1.1, 0.8], [0.7, 1.8]], smooth: true, tolerance: 1e-9}}\n"
      "objects: [{name: o, shape: v}]\n";
  const std::string e = errorOf(vase);
  EXPECT_NE(e.find("s.yaml:2:95: shape 'v': its mesh would have about"), std::string::npos) << e;
  EXPECT_NE(e.find("beyond the budget of 50 M triangles a shape: raise its tolerance, or give --max-triangles"), std::string::npos) << e;
  // A tolerance under double's resolution of the radius: the most segments (the sweep's
  // angle came out as 1/0, and its conversion as the fewest), so refused too.
  std::string below = vase;
  below.replace(below.find("1e-9"), 4, "1e-17");
  EXPECT_NE(errorOf(below).find("x 4,096 sweep segments"), std::string::npos) << errorOf(below);
  // The budget is a bound on the count: exactly at it loads, one below it does not.
  // (3 profile segments x 10 steps x 2, and the two caps of the partial sweep: one triangle each.)
  const std::string small = "camera: {position: [0, -5, 0], look_at: [0, 0, 0]}\n"
                            "shapes: {v: {profile: [[1, 0], [2, 1], [1, 2]], closed: true, sweep: 270, segments: 10}}\n"
                            "objects: [{name: o, shape: v}]\n";
  EXPECT_EQ(loadSceneFromString(small, "s.yaml", LoadLimits{62}).shapes.size(), 1u);
  try {
    loadSceneFromString(small, "s.yaml", LoadLimits{61});
    ADD_FAILURE() << "a budget of 61 triangles took a mesh of 62";
  } catch (const SceneError& error) {
    EXPECT_NE(std::string(error.what()).find("s.yaml:2:85: shape 'v': its mesh would have about 62 triangles"), std::string::npos)
        << error.what();
    EXPECT_NE(std::string(error.what()).find("or lower its segments"), std::string::npos);
  }
}

// Where YAML's reading differs from the writer's intent, the error points at the key's
// line and says why: an unquoted '#' starts a comment; a key without its ':'.
TEST(SceneLoader, MessagesPointAtTheKeysLine) {
  const std::string camera = "camera: {position: [0, -5, 0], look_at: [0, 0, 0]}\n";
  const std::string hash = errorOf("output: ####.png\n" + camera);
  EXPECT_NE(hash.find("s.yaml:1:9: output: expected a name, got nothing: YAML read '####.png' as a comment ('#' starts one); "
                      "quote a value with a '#' in it, \"####.png\""),
            std::string::npos)
      << hash;
  EXPECT_EQ(errorOf("output: \"out/####.png\"\n" + camera), "");
  const std::string colon = errorOf(camera +
                                    "shapes: {s: {profile: [[1, 0], [1, 1]]}}\nobjects:\n  - name: o\n    shape: s\n"
                                    "    material clay\n    translation: [0, 0, 0]\n");
  EXPECT_NE(colon.find("s.yaml:6:5: YAML syntax error: 'material clay' has no ':' after its key (write 'key: value')"), std::string::npos)
      << colon;
  const std::string flow = errorOf(camera + "shapes: {s: {profile: [[1, 0], [1, 1]]}}\nobjects: [{name: o, shape s}]\n");
  EXPECT_NE(flow.find("s.yaml:3:21: unknown key 'shape s' in object 1 (a ':' missing after 'shape'?)"), std::string::npos) << flow;
  const std::string tab = errorOf(camera + "shapes:\n  s:\n\tprofile: [[1, 0], [1, 1]]\n");
  EXPECT_NE(tab.find("s.yaml:4:1: YAML syntax error: a tab in the indentation (YAML indents with spaces only)"), std::string::npos) << tab;
}

// Materials: OpenPBR Surface's keys, checked; the first materials' keys read onto them by
// the documented rule; the two sets never mixed in one material.
TEST(SceneLoaderMaterials, OpenPbrKeysAreReadAndChecked) {
  const std::string head = "camera: {position: [0, -5, 0], look_at: [0, 0, 0]}\nmaterials:\n  m: ";
  const SceneDesc s = loadSceneFromString(head +
      "{base_weight: 0.5, base_color: [1, 0.5, 0.25], base_metalness: 0.3, base_diffuse_roughness: 0.2, specular_weight: 0.7,"
      " specular_color: [1, 0.9, 0.8], specular_roughness: 0.1, specular_ior: 2.4, transmission_weight: 0.6,"
      " transmission_color: [0.2, 0.4, 0.6], transmission_depth: 3, coat_weight: 0.9, coat_color: [0.9, 0.9, 0.7],"
      " coat_roughness: 0.05, coat_ior: 1.4, emission_luminance: 5, emission_color: [1, 0.5, 0], geometry_thin_walled: true,"
      " geometry_opacity: 0.25}\n", "m.yaml");
  const MaterialDesc& m = s.materials[0];
  EXPECT_EQ(m.baseWeight, 0.5);
  EXPECT_EQ(m.baseColor, glm::dvec3(1, 0.5, 0.25));
  EXPECT_EQ(m.baseMetalness, 0.3);
  EXPECT_EQ(m.specularIor, 2.4);
  EXPECT_EQ(m.transmissionDepth, 3);
  EXPECT_EQ(m.coatIor, 1.4);
  EXPECT_EQ(m.emission(), glm::dvec3(5, 2.5, 0));
  EXPECT_TRUE(m.thinWalled);
  EXPECT_EQ(m.geometryOpacity, 0.25);
  // Defaults: OpenPBR's.
  const MaterialDesc d = loadSceneFromString(head + "{}\n", "m.yaml").materials[0];
  EXPECT_EQ(d.baseColor, glm::dvec3(0.8));
  EXPECT_EQ(d.specularWeight, 1);
  EXPECT_EQ(d.specularRoughness, 0.3);
  EXPECT_EQ(d.specularIor, 1.5);
  EXPECT_EQ(d.coatIor, 1.6);
  // Bad values: file:line:col.
  EXPECT_NE(errorOf(head + "{specular_ior: 0.9}\n").find("s.yaml:3:21: material 'm' specular_ior: 0.9 is out of range [1, 3]"),
            std::string::npos) << errorOf(head + "{specular_ior: 0.9}\n");
  EXPECT_NE(errorOf(head + "{coat_weight: 1.5}\n").find("coat_weight: 1.5 is out of range [0, 1]"), std::string::npos);
  const std::string bright = errorOf(head + "{base_color: [0.5, 1.2, 0]}\n");
  EXPECT_NE(bright.find("s.yaml:3:25: material 'm' base_color: components must be <= 1"), std::string::npos) << bright;
  EXPECT_NE(bright.find("component 2 is 1.2"), std::string::npos) << bright;
  const std::string nan = errorOf(head + "{coat_roughness: .nan}\n");
  EXPECT_NE(nan.find("s.yaml:3:23: material 'm' coat_roughness: must be a finite number, got .nan (YAML's NaN)"), std::string::npos) << nan;
  EXPECT_NE(errorOf(head + "{specular_ior: -.Inf}\n").find("must be a finite number, got -.Inf (YAML's infinity)"), std::string::npos);
  EXPECT_NE(errorOf(head + "{transmission_depth: -1}\n").find("transmission_depth: -1 is out of range"), std::string::npos);
  const std::string typo = errorOf(head + "{specular_roughnes: 0.2}\n");
  EXPECT_NE(typo.find("s.yaml:3:7: unknown key 'specular_roughnes' in material 'm' (did you mean 'specular_roughness'?)"),
            std::string::npos) << typo;
}

TEST(SceneLoaderMaterials, FirstMaterialsKeysMapOntoOpenPbr) {
  const std::string head = "camera: {position: [0, -5, 0], look_at: [0, 0, 0]}\nmaterials:\n  m: ";
  const MaterialDesc plain = loadSceneFromString(head + "{color: [0.5, 0.6, 0.7]}\n", "m.yaml").materials[0];
  EXPECT_EQ(plain.baseColor, glm::dvec3(0.5, 0.6, 0.7));
  EXPECT_EQ(plain.specularWeight, 0) << "no highlight unless `specular` asks for one";
  const MaterialDesc gloss = loadSceneFromString(head + "{specular: 0.4, roughness: 0.2}\n", "m.yaml").materials[0];
  EXPECT_EQ(gloss.specularWeight, 0.4);
  EXPECT_EQ(gloss.specularRoughness, 0.2);
  EXPECT_EQ(gloss.baseMetalness, 0);
  const SceneDesc mirrorScene =
      loadSceneFromString(head + "{color: [0.9, 0.9, 0.9], specular: 0.2, roughness: 0.4, reflectivity: 0.7}\n", "m.yaml");
  const MaterialDesc& mirror = mirrorScene.materials[0];
  EXPECT_EQ(mirror.baseMetalness, 0.7);
  EXPECT_EQ(mirror.specularRoughness, 0) << "the mirror stays sharp";
  EXPECT_EQ(mirror.specularWeight, 1);
  // ... so what `specular` and `roughness` asked for is not rendered, and the user is told.
  ASSERT_EQ(mirrorScene.warnings.size(), 2u);
  EXPECT_NE(mirrorScene.warnings[0].find("m.yaml:3:41: material 'm': 'specular' has no effect beside 'reflectivity'"), std::string::npos)
      << mirrorScene.warnings[0];
  EXPECT_NE(mirrorScene.warnings[1].find("m.yaml:3:57: material 'm': 'roughness' has no effect beside 'reflectivity'"), std::string::npos)
      << mirrorScene.warnings[1];
  EXPECT_TRUE(loadSceneFromString(head + "{color: [0.9, 0.9, 0.9], reflectivity: 0.7}\n", "m.yaml").warnings.empty());
  EXPECT_TRUE(loadSceneFromString(head + "{specular: 0.4, roughness: 0.2}\n", "m.yaml").warnings.empty());
  const MaterialDesc lamp = loadSceneFromString(head + "{emission: [8, 4, 2]}\n", "m.yaml").materials[0];
  EXPECT_EQ(lamp.emissionLuminance, 8);
  EXPECT_EQ(lamp.emissionColor, glm::dvec3(1, 0.5, 0.25));
  EXPECT_EQ(lamp.emission(), glm::dvec3(8, 4, 2));
  const std::string mixed = errorOf(head + "{base_color: [1, 1, 1],\n      roughness: 0.3}\n");
  EXPECT_NE(mixed.find("s.yaml:4:7: material 'm': 'roughness' is a key of the first materials and 'base_color' (line 3) an OpenPBR one"),
            std::string::npos) << mixed;
}
