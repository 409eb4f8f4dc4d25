#pragma once
// The integrator for one 4x4 block of pixels: for each sample, a 16-wide packet of
// camera rays, then shadow packets per light sample and mirror packets per bounce.
// Shading works on structure-of-arrays lanes so that the compiler can vectorise it.
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "trace/embree_accel.h"
#include "trace/ray_packet.h"
#include "trace/shading.h"
#include "spindle/image/framebuffer.h"
#include "spindle/geometry/mesh.h"
#include "spindle/trace/renderer.h"

namespace spindle {

constexpr int kBlock = 4;  // a packet covers kBlock x kBlock pixels

/// Per object, per frame: what shading needs, computed once per frame.
/// Per Embree instance id: the objects' static instances, then the moving ones.
struct FrameInstance {
  glm::mat3 normalFromObject;  // inverse transpose of the linear part
  const TriangleMesh* mesh;
  int material;
  float id;
  int motion = -1;  // moving: index into FrameData::motions (normals at the ray's time)
  int object = 0;   // index into SceneDesc::objects
};

/// A 4x4 matrix for the kernels, column-major as glm's (m[column][row]): the kernels
/// use no glm operator (tests/kernel_symbols.sh).
struct Mat4f {
  float m[4][4];
};

/// The camera at one time, in the tracer's floats.
struct CameraStep {
  glm::vec3 position, forward, right, up;
  float tanHalfFov = 1;
  float aperture = 0, focusDistance = 1;  // a thin lens; aperture 0: a pinhole
};

/// An emitting object that the path integrator samples by area: its triangles in world
/// space at the frame's time. (Objects that move in the shutter are found by BSDF
/// sampling alone: their triangles are elsewhere at each ray's time.)
struct Emitter {
  glm::vec3 emission{0};
  std::vector<glm::vec3> corner, edge1, edge2;  // per triangle: a vertex and the edges from it
  // Walker's alias table over the triangles by area: slot k of n is picked with chance
  // 1/n, and keeps triangle k with chance `keep[k]`, else gives `alias[k]`.
  std::vector<float> keep;
  std::vector<std::uint32_t> alias;
  float area = 0;
  float pick = 0;  // the chance that a light sample picks this emitter (∝ area × mean emission)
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
  /// The motion pass: world-from-object per object and the camera's world-to-NDC (glm's
  /// column vectors: ndc = M · p, then / w) at this frame's time and the next's.
  std::vector<Mat4f> objectNow, objectNext;
  Mat4f ndcNow{}, ndcNext{};
  /// render.integrator: path: the emitting objects, and per object its emitter or -1.
  std::vector<Emitter> emitters;
  std::vector<int> emitterOfObject;
};

/// What the tracer reads; fixed for the life of a Renderer.
struct TracerScene {
  const EmbreeAccel* accel = nullptr;
  std::vector<Material> materials;  // the scene's, then the default
  std::vector<Light> lights;
  Background background;
  glm::vec3 ambient{0};
  bool ground = false;
  float groundHeight = 0, checkerSize = 1;
  int groundMaterial = 0, checkerMaterial = -1;
  int width = 1, height = 1, samples = 1, maxDepth = 0;
  std::uint64_t seed = 0;
  bool aovs = false;                    // any of depth, normal, albedo, id, motion asked for
  bool motionPass = false;
  bool transparentFilm = false;         // camera rays add no sky; A = coverage (else 1)
  bool path = false;                    // render.integrator: path (path_tracer.cpp)
  LightSampling lightSampling = LightSampling::Mis;
  float clamp = 0;                      // path: the largest channel of an indirect contribution; 0: off
  float noiseThreshold = 0;             // adaptive sampling (render.noise_threshold); 0: off
  int minSamples = 0;                   // ... the samples a pixel takes before it may stop
  bool emissive = false;                // a material emits: hits add its emission
  bool randomLights = false;            // an area light: shading draws random numbers
  std::vector<glm::vec2> samplePattern;  // stratified offsets, shifted per pixel
  std::vector<float> timePattern;        // stratified shutter times in [0, 1), shifted per pixel
};

/// Traces the 4x4 block at (bx, by) into fb. packet_tracer.cpp is compiled once per
/// instruction set, each build in its own namespace; shading_isa.cpp picks one per CPU.
/// Every build computes the same IEEE operations in the same order, so the bits agree.
using TraceBlockFn = void (*)(const TracerScene& scene, const FrameData& frame, int bx, int by, Framebuffer& fb,
                              FrameStats& stats);
#define SPINDLE_DECLARE_KERNEL(ns)                                                                                    \
  namespace ns {                                                                                                     \
  void traceBlock(const TracerScene& scene, const FrameData& frame, int bx, int by, Framebuffer& fb, FrameStats& stats); \
  }
SPINDLE_DECLARE_KERNEL(kernel_baseline)
SPINDLE_DECLARE_KERNEL(kernel_avx2)
SPINDLE_DECLARE_KERNEL(kernel_avx512)
#undef SPINDLE_DECLARE_KERNEL

}  // namespace spindle
