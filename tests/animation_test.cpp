// evaluate(scene, frame): tracks, clamping, T·R·S, and the camera.
#include <cmath>

#include <gtest/gtest.h>

#include "test_support.h"

#include "spindle/animation/animation.h"
#include "spindle/animation/interpolation.h"
#include "spindle/scene/scene_loader.h"
#include "spindle/support/constants.h"

using namespace spindle;
using spindle::test::angleBetween;

namespace {

SceneDesc scene(const std::string& objectBody, const std::string& camera = "{position: [0, -5, 0], look_at: [0, 0, 0]}") {
  return loadSceneFromString("fps: 24\ncamera: " + camera +
                                 "\nshapes: {s: {profile: [[1, 0], [1, 1]]}}\nobjects:\n  - name: o\n    shape: s\n" + objectBody,
                             "a.yaml");
}
}  // namespace

// Time is (frame - 1) / fps, so frame 24 at 24 fps is 23/24 s (a worked example).
TEST(Animation, TimeOfFrame) {
  const SceneDesc s = scene("");
  EXPECT_DOUBLE_EQ(evaluate(s, 24).time, 23.0 / 24);
  EXPECT_EQ(evaluate(s, 1).time, 0);
}

// Before the first key and after the last the value holds; between keys slerp moves at
// constant speed: the halfway frame is half the angle.
TEST(Animation, SlerpTrackClampsAndInterpolates) {
  const SceneDesc s = scene(R"(    rotation:
      keys:
        - {frame: 11, axis: [1, 1, 0], angle: 0}
        - {frame: 21, axis: [1, 1, 0], angle: 150}
)");
  const glm::dquat first = s.objects[0].rotation.keys[0].q, last = s.objects[0].rotation.keys[1].q;
  EXPECT_EQ(evaluate(s, -3).objects[0].rotation, first);
  EXPECT_EQ(evaluate(s, 11).objects[0].rotation, first);
  EXPECT_EQ(evaluate(s, 21).objects[0].rotation, last);
  EXPECT_EQ(evaluate(s, 500).objects[0].rotation, last);
  EXPECT_NEAR(angleBetween(evaluate(s, 16).objects[0].rotation, first) * 180 / kPi, 75, 1e-9);
  EXPECT_NEAR(angleBetween(evaluate(s, 13).objects[0].rotation, first) * 180 / kPi, 30, 1e-9);
}

// world_from_object = T · R · S: scale, then rotate about the origin, then translate.
TEST(Animation, WorldFromObjectIsTRS) {
  const SceneDesc s = scene(R"(    rotation: {axis: [0, 0, 1], angle: 90}
    translation: [10, 0, 0]
    scale: [2, 1, 1]
)");
  const glm::dmat4 m = evaluate(s, 1).objects[0].worldFromObject;
  const glm::dvec4 p = m * glm::dvec4(1, 0, 0, 1);  // scaled to (2,0,0), rotated to (0,2,0), moved to (10,2,0)
  EXPECT_NEAR(p.x, 10, 1e-12);
  EXPECT_NEAR(p.y, 2, 1e-12);
  EXPECT_NEAR(p.z, 0, 1e-12);
}

TEST(Animation, VectorInterpolations) {
  const std::string keys = "      keys:\n        - {frame: 1, value: [0, 0, 0]}\n        - {frame: 3, value: [2, 0, 0]}\n        - {frame: 5, value: [2, 2, 0]}\n";
  const SceneDesc lin = scene("    translation:\n" + keys);
  EXPECT_NEAR(evaluate(lin, 2).objects[0].translation.x, 1, 1e-12);
  const SceneDesc step = scene("    translation:\n      interpolation: step\n" + keys);
  EXPECT_EQ(evaluate(step, 2.9).objects[0].translation.x, 0);
  EXPECT_EQ(evaluate(step, 3).objects[0].translation.x, 2);
  const SceneDesc cr = scene("    translation:\n      interpolation: catmull-rom\n" + keys);
  // Passes through the keys; C1 at the middle key: one-sided slopes agree.
  EXPECT_NEAR(evaluate(cr, 3).objects[0].translation.x, 2, 1e-12);
  const double h = 1e-5;
  const glm::dvec3 left = (evaluate(cr, 3).objects[0].translation - evaluate(cr, 3 - h).objects[0].translation) / h;
  const glm::dvec3 right = (evaluate(cr, 3 + h).objects[0].translation - evaluate(cr, 3).objects[0].translation) / h;
  EXPECT_NEAR(left.x, right.x, 1e-4);
  EXPECT_NEAR(left.y, right.y, 1e-4);
}

// SQUAD is smooth through the keys (C1: the angular velocity is continuous at a key).
TEST(Animation, SquadIsC1AtKeys) {
  const SceneDesc s = scene(R"(    rotation:
      interpolation: squad
      keys:
        - {frame: 1, axis: [1, 0, 0], angle: 0}
        - {frame: 11, axis: [0, 1, 0], angle: 60}
        - {frame: 21, axis: [0, 0, 1], angle: 120}
        - {frame: 31, axis: [1, 1, 1], angle: 30}
)");
  for (double key : {11.0, 21.0}) {
    const double h = 1e-4;
    const glm::dquat a = evaluate(s, key - h).objects[0].rotation, b = evaluate(s, key).objects[0].rotation,
                     c = evaluate(s, key + h).objects[0].rotation;
    EXPECT_NEAR(glm::length(b), 1, 1e-12);
    const glm::dquat wl = (b * glm::conjugate(a)), wr = (c * glm::conjugate(b));
    // The relative rotations over the two half-steps are equal to first order.
    EXPECT_NEAR(wl.x, wr.x, 1e-6);
    EXPECT_NEAR(wl.y, wr.y, 1e-6);
    EXPECT_NEAR(wl.z, wr.z, 1e-6);
  }
  // Through the keys exactly.
  EXPECT_NEAR(angleBetween(evaluate(s, 21).objects[0].rotation, s.objects[0].rotation.keys[2].q), 0, 1e-7);
}

// Euler interpolation passes through the lock on a path that is not slerp's: the same
// end orientations, a different middle.
TEST(Animation, EulerInterpolationDiffersFromSlerp) {
  const std::string keys = "      keys:\n        - {frame: 1, euler: [0, 0, 0]}\n        - {frame: 25, euler: [90, 90, 90]}\n";
  const SceneDesc e = scene("    rotation:\n      interpolation: euler\n" + keys);
  const SceneDesc l = scene("    rotation:\n      interpolation: slerp\n" + keys);
  EXPECT_NEAR(angleBetween(evaluate(e, 25).objects[0].rotation, evaluate(l, 25).objects[0].rotation), 0, 1e-7);
  EXPECT_GT(angleBetween(evaluate(e, 13).objects[0].rotation, evaluate(l, 13).objects[0].rotation), 0.1);
}

// q and -q keys are the same orientation: no motion.
TEST(Animation, OppositeQuaternionKeysDoNotMove) {
  const SceneDesc s = scene(R"(    rotation:
      keys:
        - {frame: 1, quaternion: [0.5, 0.5, 0.5, 0.5]}
        - {frame: 9, quaternion: [-0.5, -0.5, -0.5, -0.5]}
)");
  for (int f = 1; f <= 9; ++f) EXPECT_NEAR(angleBetween(evaluate(s, f).objects[0].rotation, s.objects[0].rotation.keys[0].q), 0, 1e-7);
}

TEST(Animation, CameraBasis) {
  const SceneDesc s = scene("", "{position: [0, -5, 0], look_at: [0, 0, 0], up: [0, 0, 1], fov: 35}");
  const CameraState c = evaluate(s, 1).camera;
  EXPECT_NEAR(c.forward.y, 1, 1e-15);
  EXPECT_NEAR(c.right.x, 1, 1e-15);
  EXPECT_NEAR(c.up.z, 1, 1e-15);
  EXPECT_EQ(c.fovDegrees, 35);
}

// A camera flying over the pole (looking straight down on the way) keeps its roll
// continuous: the right vector never jumps between frames, and never becomes NaN.
TEST(Animation, CameraRollDoesNotFlipOverThePole) {
  const SceneDesc s = scene("", R"({position: {keys: [{frame: 1, value: [0, -5, 5]}, {frame: 25, value: [0, 5, 5]}]}, look_at: [0, 0, 0], up: [0, 0, 1]})");
  glm::dvec3 previous = evaluate(s, 1).camera.right;
  for (double f = 1; f <= 25; f += 0.25) {
    const CameraState c = evaluate(s, f).camera;
    ASSERT_TRUE(std::isfinite(c.right.x) && std::isfinite(c.up.z));
    EXPECT_GT(glm::dot(c.right, previous), 0.99) << "frame " << f;
    EXPECT_NEAR(glm::dot(c.right, c.forward), 0, 1e-9);
    previous = c.right;
  }
  // Straight down at the middle: still a valid orthonormal basis.
  const CameraState mid = evaluate(s, 13).camera;
  EXPECT_NEAR(mid.forward.z, -1, 1e-12);
  EXPECT_NEAR(glm::length(mid.up), 1, 1e-12);
}

TEST(Animation, CameraOrientationTrack) {
  const SceneDesc s = scene("", "{position: [0, 0, 0], orientation: {axis: [0, 0, 1], angle: 90}}");
  const CameraState c = evaluate(s, 1).camera;
  // Identity looks along +y; a quarter turn about z looks along -x.
  EXPECT_NEAR(c.forward.x, -1, 1e-12);
  EXPECT_NEAR(c.up.z, 1, 1e-12);
}

// With a pivot, rotation and scale keep the pivot fixed: the seed scene's torus (centre line at
// z = 2) turns about its own centre.
TEST(Animation, PivotIsFixedByRotationAndScale) {
  const SceneDesc s = scene(R"(    pivot: [0, 0, 2]
    rotation: {axis: [1, 1, 0], angle: 150}
    scale: [2, 2, 2]
    translation: [1, 0, 0]
)");
  const glm::dmat4 m = evaluate(s, 1).objects[0].worldFromObject;
  const glm::dvec4 c = m * glm::dvec4(0, 0, 2, 1);
  EXPECT_NEAR(c.x, 1, 1e-12);
  EXPECT_NEAR(c.y, 0, 1e-12);
  EXPECT_NEAR(c.z, 2, 1e-12);
}

// A crane shot: over the top of its look_at point, 0.05 to the side of the
// pole. The right vector turns once there and never alternates, the camera ends upright,
// and every frame's camera is the same whether the frames are evaluated in order, alone,
// or from a scene loaded afresh (one farm task per frame).
// A camera that flies through its look_at point looks back upright at once, not after
// the next point of the roll's quarter-frame grid: a shutter sees the times between.
TEST(Animation, ThroughTheLookAtPointUprightAtOnce) {
  const SceneDesc s = scene("", R"({position: {keys: [{frame: 1.1, value: [0, -5, 1]}, {frame: 2.7, value: [0, 5, 1]}]}, look_at: [0, 0, 1]})");
  for (double f = 1.1; f <= 2.7; f += 1.0 / 64) {
    const CameraState c = evaluate(s, f).camera;
    EXPECT_GT(c.up.z, 0.99) << "frame " << f;
  }
}

TEST(Animation, CraneOverThePoleTurnsOnceAndNeverAlternates) {
  const std::string crane = R"({position: {interpolation: linear, keys: [{frame: 1, value: [0, -8, 6]}, {frame: 5, value: [0.05, 0, 10]}, {frame: 9, value: [0, 8, 6]}]}, look_at: [0, 0, 0]})";
  const SceneDesc s = scene("", crane);
  glm::dvec3 previous = evaluate(s, 1).camera.right;
  for (double f = 1; f <= 9; f += 0.125) {
    const CameraState c = evaluate(s, f).camera;
    EXPECT_GT(glm::dot(c.right, previous), 0) << "frame " << f << ": the right vector reversed";
    EXPECT_NEAR(glm::dot(c.right, c.forward), 0, 1e-9);
    previous = c.right;
  }
  EXPECT_GT(evaluate(s, 1).camera.up.z, 0.5);
  EXPECT_GT(evaluate(s, 9).camera.up.z, 0.5) << "upside down after the pole";
  for (int f : {9, 6, 5, 7, 1, 8}) {  // any order, and a fresh load for each
    const CameraState alone = evaluate(scene("", crane), f).camera, inOrder = evaluate(s, f).camera;
    EXPECT_EQ(alone.right, inOrder.right) << "frame " << f;
    EXPECT_EQ(alone.up, inOrder.up) << "frame " << f;
  }
}

// Straight through the look_at point: the view turns round, the camera stays upright,
// and at the instant position and look_at meet it keeps the last direction it had.
TEST(Animation, CameraThroughItsLookAtStaysUpright) {
  const SceneDesc s = scene("", R"({position: {interpolation: linear, keys: [{frame: 1, value: [0, -4, 1]}, {frame: 9, value: [0, 4, 1]}]}, look_at: [0, 0, 1]})");
  for (double f = 1; f <= 9; f += 0.25) {
    const CameraState c = evaluate(s, f).camera;
    EXPECT_NEAR(c.up.z, 1, 1e-12) << "frame " << f;
    EXPECT_NEAR(c.forward.y, f <= 5 ? 1 : -1, 1e-12) << "frame " << f;
  }
}

// A scene built in code (no loader, so no roll grid yet) gets the same camera.
TEST(Animation, CameraRollWithoutTheLoadersGrid) {
  const SceneDesc loaded = scene("", R"({position: {keys: [{frame: 1, value: [0, -5, 5]}, {frame: 25, value: [0, 5, 5]}]}, look_at: [0, 0, 0]})");
  SceneDesc bare = loaded;
  bare.camera.roll = {};
  for (int f : {1, 12, 13, 14, 25}) EXPECT_EQ(evaluate(bare, f).camera.right, evaluate(loaded, f).camera.right) << f;
}

// Zero scale hides an object (any component below 1e-12); negative scale mirrors it and
// keeps it. frameProblem finds nothing wrong with either.
TEST(Animation, ZeroScaleHidesNegativeScaleMirrors) {
  const SceneDesc s = scene(R"(    scale: {interpolation: linear, keys: [{frame: 1, value: [1, 1, 1]}, {frame: 5, value: [-1, 1, 1]}]}
)");
  EXPECT_TRUE(isVisible(evaluate(s, 1).objects[0]));
  EXPECT_FALSE(isVisible(evaluate(s, 3).objects[0]));  // x scale 0
  const ObjectState mirrored = evaluate(s, 5).objects[0];
  EXPECT_TRUE(isVisible(mirrored));
  EXPECT_LT(glm::determinant(glm::dmat3(mirrored.worldFromObject)), 0);
  for (int f = 1; f <= 5; ++f) EXPECT_FALSE(frameProblem(s, evaluate(s, f))) << f;
  ObjectState tiny;
  tiny.scale = {1, 1e-13, 1};
  EXPECT_FALSE(isVisible(tiny));
  tiny.scale = {1, -1e-11, 1};
  EXPECT_TRUE(isVisible(tiny));
}

// interpolation: axis_angle: the angle linear in time about the keys' one axis, any
// number of turns; where consecutive keys are under 180° apart, slerp's rotation.
TEST(Animation, AxisAngleInterpolation) {
  const SceneDesc wheel = scene("    rotation: {interpolation: axis_angle, keys: [{frame: 1, axis: [0, 0, 2], angle: 0}, "
                                "{frame: 49, axis: [0, 0, 1], angle: 21600}]}\n");
  for (double frame : {1.0, 1.5, 2.0, 13.0, 48.9}) {
    const double degrees = 21600 * (frame - 1) / 48;
    const glm::dquat q = evaluateRotation(wheel.objects[0].rotation, wheel.timeOfFrame(frame));
    EXPECT_NEAR(q.w, std::cos(degrees * kRadiansPerDegree / 2), 1e-9) << frame;
    EXPECT_NEAR(q.z, std::sin(degrees * kRadiansPerDegree / 2), 1e-9) << frame;
  }
  const char* keys = "keys: [{frame: 1, axis: [1, 1, 0], angle: 10}, {frame: 9, axis: [1, 1, 0], angle: 170}, "
                     "{frame: 17, axis: [1, 1, 0], angle: -5}]}\n";
  const SceneDesc a = scene(std::string("    rotation: {interpolation: axis_angle, ") + keys);
  const SceneDesc b = scene(std::string("    rotation: {interpolation: slerp, ") + keys);
  for (double frame = 1; frame <= 17; frame += 0.75)
    EXPECT_LT(angleBetween(evaluateRotation(a.objects[0].rotation, a.timeOfFrame(frame)),
                           evaluateRotation(b.objects[0].rotation, b.timeOfFrame(frame))),
              1e-6)
        << frame;
}

TEST(Animation, AxisAngleNeedsOneAxisAndAxisAngleKeys) {
  auto error = [](const std::string& body) {
    try {
      scene(body);
    } catch (const SceneError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error("    rotation: {interpolation: axis_angle, keys: [{frame: 1, axis: [0, 0, 1], angle: 0}, "
                  "{frame: 2, quaternion: [1, 0, 0, 0]}]}\n")
                .find("key 2: 'interpolation: axis_angle' needs every key in axis + angle form"),
            std::string::npos);
  EXPECT_NE(error("    rotation: {interpolation: axis_angle, keys: [{frame: 1, axis: [0, 0, 1], angle: 0}, "
                  "{frame: 2, axis: [0, 0, -1], angle: 90}]}\n")
                .find("key 2: 'interpolation: axis_angle' needs one axis on all keys"),
            std::string::npos);
}

// A hold between equal keys: squad and catmull-rom drift (13°; 5 -> 5.62) unless
// clamped, which holds exactly there and leaves the other spans smooth.
TEST(Animation, ClampedSquadAndCatmullRomHold) {
  const char* rotationKeys = "keys: [{frame: 1, axis: [0, 0, 1], angle: 0}, {frame: 10, axis: [1, 0, 0], angle: 90}, "
                             "{frame: 20, axis: [1, 0, 0], angle: 90}, {frame: 30, axis: [0, 1, 0], angle: 60}]}\n";
  const SceneDesc loose = scene(std::string("    rotation: {interpolation: squad, ") + rotationKeys);
  const SceneDesc held = scene(std::string("    rotation: {interpolation: squad, clamp: true, ") + rotationKeys);
  const glm::dquat hold = held.objects[0].rotation.keys[1].q;
  double drift = 0;
  for (double frame = 10; frame <= 20; frame += 0.5) {
    drift = std::max(drift, angleBetween(evaluateRotation(loose.objects[0].rotation, loose.timeOfFrame(frame)), hold));
    EXPECT_LT(angleBetween(evaluateRotation(held.objects[0].rotation, held.timeOfFrame(frame)), hold), 1e-6) << frame;
  }
  EXPECT_GT(drift, 0.05) << "squad unclamped drifts between equal keys (what clamp is for)";
  // Away from the hold, still through every key.
  for (size_t k = 0; k < 4; ++k)
    EXPECT_LT(angleBetween(evaluateRotation(held.objects[0].rotation, held.objects[0].rotation.keys[k].time), held.objects[0].rotation.keys[k].q),
              1e-6);

  const char* vectorKeys = "keys: [{frame: 1, value: [0, 0, 0]}, {frame: 10, value: [5, 1, 0]}, {frame: 20, value: [5, 3, 0]}, "
                           "{frame: 30, value: [0, 2, 0]}]}\n";
  const SceneDesc over = scene(std::string("    translation: {interpolation: catmull-rom, ") + vectorKeys);
  const SceneDesc flat = scene(std::string("    translation: {interpolation: catmull-rom, clamp: true, ") + vectorKeys);
  double most = 0, mostClamped = 0;
  for (double frame = 1; frame <= 30; frame += 0.25) {
    most = std::max(most, evaluateVector(over.objects[0].translation, over.timeOfFrame(frame)).x);
    const glm::dvec3 v = evaluateVector(flat.objects[0].translation, flat.timeOfFrame(frame));
    mostClamped = std::max(mostClamped, v.x);
    if (frame >= 10 && frame <= 20) {
      EXPECT_EQ(v.x, 5) << frame;  // x holds between the equal keys
    }
  }
  EXPECT_GT(most, 5.1) << "catmull-rom unclamped overshoots the hold";
  EXPECT_LE(mostClamped, 5.0);
  // y (1 -> 3, no hold) still passes through its keys.
  EXPECT_EQ(evaluateVector(flat.objects[0].translation, flat.timeOfFrame(20)).y, 3);
}

TEST(Animation, ClampBelongsWithSquadAndCatmullRom) {
  for (const char* body : {"    rotation: {interpolation: slerp, clamp: true, keys: [{frame: 1, axis: [0, 0, 1], angle: 0}]}\n",
                           "    translation: {interpolation: linear, clamp: true, keys: [{frame: 1, value: [0, 0, 0]}]}\n"}) {
    try {
      scene(body);
      ADD_FAILURE() << body;
    } catch (const SceneError& e) {
      EXPECT_NE(std::string(e.what()).find("clamp: belongs with"), std::string::npos) << e.what();
    }
  }
}
