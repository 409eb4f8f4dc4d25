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
  /// byGround[i] = 1 where the ground lies within lane i's (tnear, tfar), else 0; those
  /// lanes are left out of the packet (valid 0, tfar -inf). Returns the lanes left.
  int (*blockedRays)(float height, RayPacket& rays, std::int32_t byGround[kPacketSize]) = nullptr;
};

#define SPINDLE_DECLARE_GROUND(ns)                                                      \
  namespace ns {                                                                       \
  void groundHits(float height, RayHitPacket& packet);                                 \
  int groundBlocks(float height, RayPacket& rays, std::int32_t byGround[kPacketSize]);  \
  }
SPINDLE_DECLARE_GROUND(kernel_baseline)
SPINDLE_DECLARE_GROUND(kernel_avx2)
SPINDLE_DECLARE_GROUND(kernel_avx512)
#undef SPINDLE_DECLARE_GROUND

}  // namespace spindle
