#pragma once
/// Motion over an open shutter: each object's track, sampled at evenly spaced time steps
/// that Embree interpolates (quaternion SLERP between steps, translation and scale
/// linearly), with as many steps as keep that path within a tolerance of the track; and
/// the camera, sampled for linear interpolation per camera sample.
///
/// Times here are "shutter times": 0 where the shutter opens, 1 where it closes.
#include <optional>
#include <vector>

#include "spindle/animation/animation.h"
#include "spindle/scene/scene.h"

namespace spindle {

/// How far the interpolated path may stray from the track: the rotation by `degrees`,
/// any point of the object by `relative` times the object's size (its reach, scaled).
struct MotionTolerance {
  double degrees = 0.1;
  double relative = 1e-3;
};

/// Embree takes at most this many time steps per instance (RTC_MAX_TIME_STEP_COUNT).
inline constexpr int kMaxTimeSteps = 129;
/// No step turns an object by more than this (Embree's SLERP takes the short arc).
inline constexpr double kMaxStepDegrees = 90;

/// One Embree instance's worth of motion: `steps` (2 to kMaxTimeSteps) at evenly spaced
/// shutter times from `start` to `end`; the instance is there for those times only.
struct MotionSegment {
  double start = 0, end = 1;
  std::vector<ObjectState> steps;
};

struct ObjectMotion {
  bool moves = false;  ///< false: the same transform over the whole shutter (a static instance)
  /// Where it moves: the stretches of the shutter where it is visible. A scale that passes
  /// through zero splits them, so that no singular transform reaches Embree.
  std::vector<MotionSegment> segments;
};

/// Seconds at shutter time u of a frame whose shutter spans [openFrame, closeFrame].
double shutterSeconds(const SceneDesc& scene, double openFrame, double closeFrame, double u);

/// The motion of object `index` over the shutter [openFrame, closeFrame] (frame times).
ObjectMotion objectMotion(const SceneDesc& scene, size_t index, double openFrame, double closeFrame,
                          const MotionTolerance& tolerance = {});

/// What Embree interpolates between two steps at fraction u: SLERP on the short arc for
/// the rotation, linear translation and scale, composed about `pivot`.
ObjectState interpolateSteps(const ObjectState& a, const ObjectState& b, const glm::dvec3& pivot, double u);

/// The state of `motion` at shutter time u (as Embree traces it), or nothing where the
/// object is left out (no segment holds u).
std::optional<ObjectState> motionAt(const ObjectMotion& motion, const glm::dvec3& pivot, double u);

/// The camera over the shutter: `steps` evenly spaced from shutter time 0 to 1, for
/// linear interpolation per sample; one step when it does not move.
struct CameraMotion {
  std::vector<CameraState> steps;
  bool moves() const { return steps.size() > 1; }
};

CameraMotion cameraMotion(const SceneDesc& scene, double openFrame, double closeFrame);

}  // namespace spindle
