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
  /// hit becomes the ground's: tfar its distance, instance kGroundHit. The lane's other
  /// hit fields (normal, u, v, prim, geom) keep what Embree left: read none of them there.
  void (*nearestHits)(float height, RayHitPacket& packet) = nullptr;
  /// After Embree's occlusion query, its whole answer: occluded[i] = 1 where active lane
  /// i is occluded, by what Embree found (its tfar is -inf) or by the ground within its
  /// (tnear, tfar), else 0. (One pass per instruction set, in place of the accelerator's
  /// own baseline loop over Embree's answer: a pass of its own for the ground, before or
  /// after that loop, cost 1-3% of a frame.)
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
