#pragma once
// Ray intersection: one Embree scene per mesh, built once; one instance per object in a
// top-level scene whose transforms change per frame. The only file that knows Embree.
#include <memory>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "trace/ray_packet.h"
#include "spindle/geometry/mesh.h"

namespace spindle {

/// Why Embree would not take `config` as meant (a key it does not know, a key without
/// '=value'), or "" when it would. Embree itself skips what it does not know.
std::string embreeConfigProblem(const std::string& config);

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
  /// Sets every instance's world-from-object transform and whether it is there at all
  /// this frame, then commits the top level only.
  void setTransforms(const std::vector<glm::mat4>& worldFromObject, const std::vector<bool>& visible);

  /// Closest hits for the active lanes, in place: ray.tfar becomes the hit distance.
  /// `coherent` is for camera rays only.
  void intersect(RayHitPacket& packet, bool coherent) const;
  /// Sets occluded[i] for active lanes that hit anything within [tnear, tfar]
  /// (Embree overwrites their tfar).
  void occluded(RayPacket& rays, bool occluded[kPacketSize]) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace spindle
