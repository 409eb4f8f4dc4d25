#pragma once
// One frame as the kernels read it: its camera, every instance's transform and material,
// the moving instances, the emitters; made by Renderer::Impl::prepare for each frame.
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "trace/embree_accel.h"
#include "trace/lane_math.h"
#include "trace/lights.h"
#include "spindle/geometry/mesh.h"

namespace spindle {

/// Per object, per frame: what shading needs, computed once per frame.
/// Per Embree instance id: the objects' static instances, then the moving ones.
struct FrameInstance {
  Mat3 normalFromObject;  // inverse transpose of the linear part
  Mat3 worldFromObject;   // the linear part (textures' tangents; at the frame's time for a moving instance)
  const TriangleMesh* mesh;
  int material;
  float id;
  int motion = -1;  // moving: index into FrameData::motions (normals at the ray's time)
  int object = 0;   // index into SceneDesc::objects
  int solid = 0;    // bounds a solid with normals outward (1) or inward (-1); 0: a sheet (solidOrientation)
};

/// The camera at one time, in the tracer's floats.
struct CameraStep {
  glm::vec3 position, forward, right, up;
  float tanHalfFov = 1;
  float aperture = 0, focusDistance = 1;  // a thin lens; aperture 0: a pinhole
};

struct FrameData {
  int frame = 0;
  glm::vec3 camPos, camForward, camRight, camUp;
  float tanHalfFov = 1, aspect = 1;
  float aperture = 0, focusDistance = 1;  // a thin lens; aperture 0: a pinhole
  std::vector<FrameInstance> instances;
  /// Motion blur: every camera sample has a time in the shutter (Embree's ray time).
  bool shutterOpen = false;
  std::vector<CameraStep> cameraSteps;  // two or more: the camera moves, interpolated per sample
  std::vector<MovingInstance> motions;
  /// The motion and vectors passes: world-from-object per object and the camera's
  /// world-to-NDC (glm's column vectors: ndc = M · p, then / w) at this frame's time, the
  /// next frame's and (vectors) the previous one's.
  std::vector<Mat4> objectNow, objectNext, objectPrevious;
  Mat4 ndcNow{}, ndcNext{}, ndcPrevious{};
  /// render.integrator: path: the emitting objects, and per object its emitter or -1.
  std::vector<Emitter> emitters;
  std::vector<int> emitterOfObject;
};

}  // namespace spindle
