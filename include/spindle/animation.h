#pragma once
/// evaluate(scene, frame): the pure function from a frame number to every object's
/// transform and the camera. Nothing is accumulated between frames.
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include "spindle/scene.h"

namespace spindle {

struct CameraState {
  glm::dvec3 position{0};
  glm::dvec3 forward{0, 1, 0};
  glm::dvec3 up{0, 0, 1};
  glm::dvec3 right{1, 0, 0};
  double fovDegrees = 40;
};

struct ObjectState {
  glm::dquat rotation{1, 0, 0, 0};
  glm::dvec3 translation{0};
  glm::dvec3 scale{1};
  glm::dmat4 worldFromObject{1};  ///< T · R · S (about the object's pivot, default the origin)
};

struct FrameState {
  double frame = 0;
  double time = 0;
  CameraState camera;
  std::vector<ObjectState> objects;  ///< parallel to SceneDesc::objects
};

/// Orientation of a rotation track at `time` seconds (clamped outside the keys).
glm::dquat evaluateRotation(const RotationTrack& track, double time);
/// Value of a vector track at `time` seconds (clamped outside the keys).
glm::dvec3 evaluateVector(const VectorTrack& track, double time);
CameraState evaluateCamera(const CameraDesc& camera, double time, double fps);

FrameState evaluate(const SceneDesc& scene, double frame);

}  // namespace spindle
