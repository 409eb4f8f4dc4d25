#pragma once
/// evaluate(scene, frame): the pure function from a frame number to every object's
/// transform and the camera. Nothing is accumulated between frames.
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include "spindle/scene/scene.h"

namespace spindle {

struct CameraState {
  glm::dvec3 position{0};
  glm::dvec3 forward{0, 1, 0};
  glm::dvec3 up{0, 0, 1};
  glm::dvec3 right{1, 0, 0};
  double fovDegrees = 40;
  double apertureRadius = 0;  ///< 0: a pinhole
  double focusDistance = 1;   ///< along forward: the plane that is sharp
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
/// An axis_angle track's angle at `time` as written, in radians (any number of turns,
/// held before the first key and after the last); 0 for a track of another interpolation.
/// What a shutter's steps follow: the rotation alone repeats every turn.
double writtenAngle(const RotationTrack& track, double time);
/// Value of a vector track at `time` seconds (clamped outside the keys).
glm::dvec3 evaluateVector(const VectorTrack& track, double time);
/// The times (seconds) between keys where a component of a Catmull-Rom track turns (it
/// may overshoot its keys there); none for other interpolations. validate checks them.
std::vector<double> vectorTrackExtremes(const VectorTrack& track);
/// Value of a scalar track at `time` seconds (clamped outside the keys).
double evaluateScalar(const ScalarTrack& track, double time);
/// The camera at `time`. A look-at camera's right vector is ±normalize(forward × up),
/// its sign carried over continuously along camera.roll's grid (built here when it is
/// missing or for another fps); where position meets look_at, the last defined view
/// direction is kept.
CameraState evaluateCamera(const CameraDesc& camera, double time, double fps);

/// Resolves a look-at camera's roll on the grid t0 + k/(4·fps) over its keys (at most
/// 2^20 points); call again after changing its tracks. Whoever evaluates many frames of
/// a scene builds it once (the commands, the Renderer, validate's checks): without it,
/// evaluateCamera builds one for every call, with the same result.
void buildCameraRoll(CameraDesc& camera, double fps);
/// Whether camera.roll is built, for `fps`.
bool cameraRollBuilt(const CameraDesc& camera, double fps);

FrameState evaluate(const SceneDesc& scene, double frame);

/// One object at `time` seconds.
ObjectState evaluateObject(const ObjectDesc& object, double time);
/// T(translation + pivot) · R · S · T(-pivot): the world-from-object matrix.
glm::dmat4 composeWorldFromObject(const glm::dquat& rotation, const glm::dvec3& translation, const glm::dvec3& scale,
                                  const glm::dvec3& pivot);
/// A radius about the object-space origin that holds the whole shape.
double shapeReach(const ShapeDesc& shape);

/// A scale component smaller than this in magnitude counts as zero: the object vanishes
/// for that frame (scaling to zero is how an object is made to disappear).
inline constexpr double kZeroScale = 1e-12;

/// Whether the object is drawn in this state (no zero scale component).
bool isVisible(const ObjectState& object);

/// Coordinates Spindle traces: Embree refuses rays beyond ±1.8e18 (and Debian's build
/// aborts on them); a thousand times less leaves room for the rays that leave a surface.
inline constexpr double kMaxCoordinate = 1e15;

/// What makes a frame unrenderable: a camera, or a visible object, that is not finite or
/// lies (in part) beyond ±kMaxCoordinate.
struct FrameProblem {
  std::string message;  ///< e.g. "object 'p' has a transform that is not finite (check its keys)"
  int object = -1;      ///< the object at fault (index into SceneDesc::objects), -1: the camera
  SourceLoc loc;        ///< where it is written in the scene file
};

/// The frame's problem, if any. validate samples the scene's frames with it; the
/// renderer checks each frame.
std::optional<FrameProblem> frameProblem(const SceneDesc& scene, const FrameState& state);
/// The camera's part of frameProblem, and one visible object's (object `index` in `state`).
std::optional<FrameProblem> cameraProblem(const SceneDesc& scene, const CameraState& camera);
std::optional<FrameProblem> objectProblem(const SceneDesc& scene, size_t index, const ObjectState& state);

}  // namespace spindle
