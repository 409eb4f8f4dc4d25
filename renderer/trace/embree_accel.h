#pragma once
// Ray intersection: one Embree scene per mesh, built once; one instance per object in a
// top-level scene whose transforms change per frame; and the ground plane, so that every
// hit comes back from here, in one form (HitPacket). The only file that knows Embree.
#include <memory>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include "trace/ground_plane.h"
#include "trace/ray_packet.h"
#include "spindle/geometry/mesh.h"

namespace spindle {

/// Why Embree would not take `config` as meant (a key it does not know, a key without
/// '=value'), or "" when it would. Embree itself skips what it does not know.
std::string embreeConfigProblem(const std::string& config);

/// One time step of a moving instance, as Embree's quaternion decomposition holds it:
/// x ↦ translation + R(rotation) · (scale ∘ x + shift).
struct MotionStep {
  glm::quat rotation{1, 0, 0, 0};
  glm::vec3 scale{1}, shift{0}, translation{0};
};

/// The SLERP from one step's rotation to the next's, on the short arc, as far as it does not
/// depend on where between them: `to` is the second rotation on the first one's side,
/// theta the angle between them and sinTheta its sine; `linear` when they are so close
/// that the interpolation is linear (then theta and sinTheta are unused).
struct SlerpArc {
  glm::quat to{1, 0, 0, 0};
  float theta = 0, sinTheta = 0;
  bool linear = true;
};

/// An instance that moves during the shutter: `steps` evenly spaced over shutter times
/// [start, end] (Embree interpolates between them: SLERP and linear); outside it, absent.
/// arcs[k] is the SLERP from steps[k] to steps[k + 1], for the shading normals.
struct MovingInstance {
  int object = 0;  ///< the instance (object) whose mesh it shows
  float start = 0, end = 1;
  std::vector<MotionStep> steps;
  std::vector<SlerpArc> arcs;
};

struct RayLog;

class EmbreeAccel {
 public:
  /// `deviceConfig` is Embree's configuration string (e.g. "isa=avx2").
  explicit EmbreeAccel(const std::string& deviceConfig);
  ~EmbreeAccel();
  EmbreeAccel(const EmbreeAccel&) = delete;
  EmbreeAccel& operator=(const EmbreeAccel&) = delete;

  /// Builds the bottom-level scene of `mesh`; returns its index.
  int addMesh(const TriangleMesh& mesh);
  /// Adds an instance of mesh `meshIndex` to the top level; returns the instance index.
  int addInstance(int meshIndex);
  /// Adds the infinite ground plane (ground_plane.h): hits on it come back with the instance
  /// kGroundHit and their distance in tfar (no other hit field is the ground's), and it blocks shadow rays as any surface.
  /// It is resolved here, per lane, beside Embree's query rather than as an Embree user
  /// geometry: the user geometry's callbacks, one per ray, made the benchmark's frames
  /// take 1.38x as long (direct) and 1.15x (path).
  void setGround(const GroundPlane& ground);
  /// Sets every instance's world-from-object transform and whether it is there at all
  /// this frame, adds the instances that move in the shutter (with the ids
  /// instanceCount() + k, in order), then commits the top level only.
  void setTransforms(const std::vector<glm::mat4>& worldFromObject, const std::vector<bool>& visible,
                     const std::vector<MovingInstance>& moving = {});
  int instanceCount() const;  ///< the static instances, one per object
  /// The world-from-object transform Embree traces instance `id` with at shutter time
  /// `time` (tests: that the moving instances follow their tracks).
  glm::mat4 transformAt(int id, float time) const;

  /// Closest hits for the active lanes, in place: ray.tfar becomes the hit distance.
  /// `coherent` is for camera rays only.
  void intersect(RayHitPacket& packet, bool coherent) const;
  /// Sets occluded[i] to 1 for active lanes that hit anything within [tnear, tfar], the
  /// ground included, else 0 (Embree overwrites their tfar). 32-bit lanes, as the kernels'
  /// lane loops read them. (The callers count the rays cast, in their own vector code, and
  /// skip a packet with no active lane.)
  void occluded(RayPacket& rays, std::int32_t occluded[kPacketSize]) const;

  /// Benchmarks only (ray_capture.h): while `log` is set, every packet cast is kept there.
  void setCapture(RayLog* log);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace spindle
