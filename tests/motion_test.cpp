// Motion over an open shutter: the time steps Embree interpolates follow the tracks
// within the stated tolerance, and what is traced is what the tracks say.
#include <cmath>

#include <gtest/gtest.h>

#include "spindle/animation/motion.h"
#include "spindle/geometry/mesh.h"
#include "spindle/scene/scene_loader.h"
#include "trace/embree_accel.h"
#include "trace/ray_packet.h"
#include "spindle/support/constants.h"

using namespace spindle;

namespace {

SceneDesc sceneWith(const std::string& object) {
  return loadSceneFromString("render: {motion_blur: {shutter: 1}}\ncamera: {position: [0, -10, 0], look_at: [0, 0, 0]}\n"
                             "shapes: {s: {profile: [[0, 0], [1, 0.5], [0, 1]]}}\nobjects:\n  - " + object + "\n",
                             "motion.yaml");
}

double rotationError(const glm::dmat4& a, const glm::dmat4& b, double reach) {
  double e = 0;
  for (int c = 0; c < 3; ++c) e = std::max(e, glm::length(glm::dvec3(a[c] - b[c])) * reach);
  return e + glm::length(glm::dvec3(a[3] - b[3]));
}

/// Traces the object's motion through Embree and compares with the track at many times.
void expectFollowsTrack(const std::string& object, double openFrame, double closeFrame, size_t minSteps = 2) {
  SCOPED_TRACE(object);
  const SceneDesc scene = sceneWith(object);
  const ObjectMotion motion = objectMotion(scene, 0, openFrame, closeFrame);
  ASSERT_TRUE(motion.moves);
  ASSERT_FALSE(motion.segments.empty());
  EmbreeAccel accel("isa=avx2");
  const TriangleMesh mesh = buildRevolvedMesh(scene.shapes[0]);
  accel.addInstance(accel.addMesh(mesh));
  std::vector<MovingInstance> moving;
  size_t steps = 0;
  const glm::dvec3 pivot = scene.objects[0].pivot;
  for (const MotionSegment& seg : motion.segments) {
    MovingInstance m;
    m.start = static_cast<float>(seg.start), m.end = static_cast<float>(seg.end);
    for (const ObjectState& o : seg.steps) {
      m.steps.push_back({glm::quat(o.rotation), glm::vec3(o.scale), glm::vec3(-o.scale * pivot), glm::vec3(o.translation + pivot)});
      ++steps;
    }
    // No step turns by more than 90°.
    for (size_t k = 0; k + 1 < seg.steps.size(); ++k) {
      const double d = std::abs(glm::dot(seg.steps[k].rotation, seg.steps[k + 1].rotation));
      EXPECT_GE(d, std::cos(kMaxStepDegrees * kPi / 360) - 1e-12);
    }
    moving.push_back(m);
  }
  EXPECT_GE(steps, minSteps);
  accel.setTransforms({glm::mat4(1)}, {false}, moving);
  const double reach = shapeReach(scene.shapes[0]);
  double worst = 0, worstAngle = 0;
  for (int k = 0; k <= 2000; ++k) {
    const double u = k / 2000.0;
    const ObjectState truth = evaluateObject(scene.objects[0], shutterSeconds(scene, openFrame, closeFrame, u));
    if (!isVisible(truth)) continue;
    // The segment holding u (a time on a boundary: either).
    int id = -1;
    for (size_t s = 0; s < moving.size(); ++s)
      if (u >= moving[s].start && u <= moving[s].end) id = accel.instanceCount() + static_cast<int>(s);
    const double size = reach * std::max({std::abs(truth.scale.x), std::abs(truth.scale.y), std::abs(truth.scale.z)});
    if (id < 0) {
      EXPECT_LT(size, 1e-3 * reach) << "left out at u=" << u << " though visible";
      continue;
    }
    const glm::dmat4 traced(accel.transformAt(id, static_cast<float>(u)));
    worst = std::max(worst, rotationError(traced, truth.worldFromObject, reach) / std::max(size, 1e-9));
    const glm::dmat3 l(traced);
    auto axis = [&](int c) { return glm::normalize(l[c]) * (truth.scale[c] < 0 ? -1.0 : 1.0); };  // undo a mirror
    const glm::dquat q = glm::quat_cast(glm::dmat3(axis(0), axis(1), axis(2)));
    worstAngle = std::max(worstAngle, 2 * std::acos(std::min(1.0, std::abs(glm::dot(q, truth.rotation)))) * 180 / kPi);
  }
  // The tolerance (0.1°, 0.1% of the size), plus Embree's single precision.
  EXPECT_LT(worst, 1.5e-3);
  EXPECT_LT(worstAngle, 0.12);

  // Rays at shutter times hit the moving instance where the static mesh, placed by the
  // track at that time, is hit.
  EmbreeAccel still("isa=avx2");
  still.addInstance(still.addMesh(mesh));
  int agree = 0, rays = 0;
  for (int k = 0; k < 400; ++k) {
    // Every lane of a packet at its own time, as camera samples are.
    RayHitPacket a;
    double laneTime[kPacketSize];
    for (int i = 0; i < kPacketSize; ++i) {
      laneTime[i] = (i * 400 + k + 0.5) / (400.0 * kPacketSize);
      const ObjectState truth = evaluateObject(scene.objects[0], shutterSeconds(scene, openFrame, closeFrame, laneTime[i]));
      const glm::vec3 centre(truth.worldFromObject * glm::dvec4(0, 0, 0.5, 1));
      const float phi = 0.7f * static_cast<float>(i + 16 * k), dz = 0.05f * static_cast<float>(i % 7) - 0.15f;
      a.ray.valid[i] = -1;
      a.ray.ox[i] = centre.x + 10 * std::cos(phi), a.ray.oy[i] = centre.y + 10 * std::sin(phi), a.ray.oz[i] = centre.z + 0.3f;
      const glm::vec3 d = glm::normalize(glm::vec3(-std::cos(phi), -std::sin(phi), dz) + 0.05f * glm::vec3(std::sin(3 * phi), 0, 0));
      a.ray.dx[i] = d.x, a.ray.dy[i] = d.y, a.ray.dz[i] = d.z;
      a.ray.tnear[i] = 0, a.ray.tfar[i] = 1e30f, a.ray.time[i] = static_cast<float>(laneTime[i]);
    }
    RayHitPacket packet = a;
    accel.intersect(packet, k % 2 == 0);  // camera (coherent) and other rays
    RayPacket shadow = a.ray;
    std::int32_t blocked[kPacketSize];
    accel.occluded(shadow, blocked);
    for (int i = 0; i < kPacketSize; ++i) {
      const ObjectState truth = evaluateObject(scene.objects[0], shutterSeconds(scene, openFrame, closeFrame, laneTime[i]));
      if (!isVisible(truth)) continue;
      still.setTransforms({glm::mat4(truth.worldFromObject)}, {true});
      RayHitPacket b = a;
      for (int j = 0; j < kPacketSize; ++j)
        if (j != i) b.ray.setInactive(j);
      still.intersect(b, false);
      const bool ha = packet.hit.instance[i] != kNoHit, hb = b.hit.instance[i] != kNoHit;
      ++rays;
      agree += ha == hb && (!ha || std::abs(packet.ray.tfar[i] - b.ray.tfar[i]) < 1e-2f * 10) && blocked[i] == hb;
    }
  }
  EXPECT_GT(agree, 0.99 * rays) << agree << " of " << rays << " rays agree";
}

}  // namespace

TEST(Motion, StaticObjectsStayStatic) {
  const SceneDesc scene = sceneWith("{name: o, shape: s, rotation: {keys: [{frame: 1, axis: [0, 0, 1], angle: 0}, {frame: 3, axis: [0, 0, 1], angle: 90}]}}");
  EXPECT_FALSE(objectMotion(scene, 0, 3.5, 4.5).moves) << "after the last key";
  EXPECT_FALSE(objectMotion(scene, 0, -1, 0.5).moves) << "before the first key";
  EXPECT_TRUE(objectMotion(scene, 0, 2.5, 3.5).moves) << "the last key inside the shutter";
}

TEST(Motion, EmbreeFollowsSlerpWithPivotTranslationAndScale) {
  expectFollowsTrack("{name: o, shape: s, pivot: [0.5, 0, 0.5], rotation: {keys: [{frame: 1, axis: [1, 1, 0], angle: 0}, "
                     "{frame: 2, axis: [1, 1, 0], angle: 80}]}, translation: {keys: [{frame: 1, value: [0, 0, 0]}, "
                     "{frame: 2, value: [2, 1, 0]}]}, scale: {keys: [{frame: 1, value: [1, 1, 1]}, {frame: 2, value: [2, 1, 0.5]}]}}",
                     1, 2);
}

TEST(Motion, KeysInsideTheShutterAndEveryInterpolation) {
  for (const char* interp : {"slerp", "nlerp", "squad"})
    expectFollowsTrack(std::string("{name: o, shape: s, rotation: {interpolation: ") + interp +
                           ", keys: [{frame: 1, axis: [0, 0, 1], angle: 0}, {frame: 1.5, axis: [1, 0, 0], angle: 70}, "
                           "{frame: 2, axis: [0, 1, 0], angle: 60}, {frame: 2.5, axis: [0, 0, 1], angle: 120}]}}",
                       1, 2.5);
  expectFollowsTrack("{name: o, shape: s, rotation: {interpolation: euler, keys: [{frame: 1, euler: [0, 0, 0]}, "
                     "{frame: 2, euler: [170, 60, 200]}]}}", 1, 2);
  expectFollowsTrack("{name: o, shape: s, translation: {interpolation: catmull-rom, keys: [{frame: 1, value: [0, 0, 0]}, "
                     "{frame: 1.4, value: [3, 1, 0]}, {frame: 1.8, value: [0, 4, 2]}, {frame: 2.2, value: [-3, 0, 0]}]}}", 1, 2.2);
}

TEST(Motion, AWheelSpinningManyTurnsGetsTheStepsItNeeds) {
  // Forty turns in one shutter: at least 160 steps of at most 90°, more than one Embree
  // instance takes (129), so instances over parts of the shutter (whose shadow rays
  // Embree's rtcOccluded16 gets wrong: EmbreeAccel traces them as closest hits).
  expectFollowsTrack("{name: o, shape: s, rotation: {keys: " + [] {
    std::string keys = "[";
    for (int k = 0; k <= 160; ++k) keys += (k ? ", " : "") + std::string("{frame: ") + std::to_string(1 + k / 160.0) + ", axis: [1, 0, 0], angle: " + std::to_string(90 * k) + "}";
    return keys + "]";
  }() + "}}", 1, 2, 161);
}

TEST(Motion, ScaleThroughZeroNeverReachesEmbree) {
  const SceneDesc scene = sceneWith("{name: o, shape: s, scale: {keys: [{frame: 1, value: [1, 1, 1]}, {frame: 2, value: [-1, 1, 1]}]}}");
  const ObjectMotion motion = objectMotion(scene, 0, 1, 2);
  ASSERT_EQ(motion.segments.size(), 2u) << "split where scale x passes through zero";
  EXPECT_LT(motion.segments[0].end, 0.5);
  EXPECT_GT(motion.segments[1].start, 0.5);
  EXPECT_GT(motion.segments[1].start - motion.segments[0].end, 0) << "a gap around the zero";
  EXPECT_LT(motion.segments[1].start - motion.segments[0].end, 1e-5);
  for (const MotionSegment& seg : motion.segments)
    for (const ObjectState& s : seg.steps) EXPECT_GE(std::abs(s.scale.x), 1e-6);
  expectFollowsTrack("{name: o, shape: s, scale: {keys: [{frame: 1, value: [1, 1, 1]}, {frame: 2, value: [-1, 1, 1]}]}}", 1, 2);
}

TEST(Motion, HoldsBeforeTheFirstKeyAndAfterTheLast) {
  const std::string object = "{name: o, shape: s, pivot: [0, 0, 0.5], rotation: {keys: [{frame: 1, axis: [1, 1, 0], angle: 0}, "
                             "{frame: 2, axis: [1, 1, 0], angle: 60}]}}";
  expectFollowsTrack(object, 0.5, 1.5);
  expectFollowsTrack(object, 1.5, 2.5);
}

// Embree 3.13.5's rtcOccluded16 disagrees with rtcIntersect16 on some rays at times near
// an instance with a time range inside the shutter (10% of the hits, measured here): such
// frames trace their shadow rays as closest hits, and both must agree.
TEST(Motion, ShadowRaysAgreeWithCameraRaysForAnInstanceOverPartOfTheShutter) {
  const SceneDesc scene = sceneWith("{name: o, shape: s}");
  EmbreeAccel accel("isa=avx2");
  accel.addInstance(accel.addMesh(buildRevolvedMesh(scene.shapes[0])));
  MovingInstance m;
  m.start = 0.3f, m.end = 0.35f;
  for (int k = 0; k < kMaxTimeSteps; ++k) {
    const float a = static_cast<float>(k) / (kMaxTimeSteps - 1);
    m.steps.push_back(MotionStep{glm::quat(std::cos(a), std::sin(a), 0, 0), glm::vec3(1), glm::vec3(0), glm::vec3(0)});
  }
  accel.setTransforms({glm::mat4(1)}, {false}, {m});
  int disagree = 0, hits = 0;
  for (int k = 0; k < 1000; ++k) {
    RayHitPacket p;
    for (int i = 0; i < kPacketSize; ++i) {
      const float phi = 0.37f * static_cast<float>(k * 16 + i);
      p.ray.valid[i] = -1;
      p.ray.ox[i] = 10 * std::cos(phi), p.ray.oy[i] = 10 * std::sin(phi), p.ray.oz[i] = 0.5f + 0.4f * std::sin(1.3f * phi);
      const glm::vec3 d = glm::normalize(glm::vec3(-p.ray.ox[i], -p.ray.oy[i], 0.3f * std::cos(phi * 2.1f)));
      p.ray.dx[i] = d.x, p.ray.dy[i] = d.y, p.ray.dz[i] = d.z;
      p.ray.tnear[i] = 0, p.ray.tfar[i] = 1e30f;
      p.ray.time[i] = (static_cast<float>((k * 16 + i) % 997) + 0.5f) / 997;
    }
    RayPacket shadow = p.ray;
    std::int32_t blocked[kPacketSize];
    accel.intersect(p, false);
    accel.occluded(shadow, blocked);
    for (int i = 0; i < kPacketSize; ++i) {
      const bool hit = p.hit.instance[i] != kNoHit;
      hits += hit;
      disagree += hit != (blocked[i] != 0);
    }
  }
  EXPECT_GT(hits, 300);
  EXPECT_EQ(disagree, 0) << "of " << hits << " hits";
}

// interpolation: axis_angle, sixty turns in one frame: the shutter's steps follow it
// (none over 90°), as many as the turns need.
TEST(Motion, AxisAngleTurnsAsWrittenInTheShutter) {
  expectFollowsTrack("{name: o, shape: s, rotation: {interpolation: axis_angle, keys: [{frame: 1, axis: [0, 0, 1], angle: 0}, "
                     "{frame: 2, axis: [0, 0, 1], angle: 21600}]}}",
                     1, 2, 240);
}
