#pragma once
// The ground plane z = height, as the accelerator resolves it beside Embree's query
// (EmbreeAccel::setGround): two lane loops, compiled once per instruction set as the
// kernels are (ground_plane.cpp), of which the accelerator calls the build that the
// Renderer picked. One definition of where a ray meets the ground: (height - oz) / dz.
#include <cstdint>

#include "trace/ray_packet.h"

namespace spindle {

struct GroundPlane {
  float height = 0;
  /// Where the ground is nearer than the hit Embree found (or there is none), the lane's
  /// hit becomes the ground's: tfar its distance, instance kGroundHit, normal +z.
  void (*nearestHits)(float height, RayHitPacket& packet) = nullptr;
  /// After Embree's occlusion query: occluded[i] becomes 1 also where the ground lies
  /// within active lane i's (tnear, tfar). (Lanes Embree found occluded are 1 already, so
  /// the tfar it overwrote there changes nothing. Run after the query, beside the loop
  /// that reads its answer: as a pass of its own before it, the same test cost 3% of a
  /// frame.)
  void (*blockedRays)(float height, const RayPacket& rays, std::int32_t occluded[kPacketSize]) = nullptr;
};

#define SPINDLE_DECLARE_GROUND(ns)                                                      \
  namespace ns {                                                                       \
  void groundHits(float height, RayHitPacket& packet);                                 \
  void groundBlocks(float height, const RayPacket& rays, std::int32_t occluded[kPacketSize]); \
  }
SPINDLE_DECLARE_GROUND(kernel_baseline)
SPINDLE_DECLARE_GROUND(kernel_avx2)
SPINDLE_DECLARE_GROUND(kernel_avx512)
#undef SPINDLE_DECLARE_GROUND

}  // namespace spindle
