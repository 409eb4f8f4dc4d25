// ground_plane.h's lane loops, in selects so that they vectorise. Compiled once per
// instruction set (CMakeLists.txt); each build in its own namespace.
#include "trace/ground_plane.h"

#include <limits>

#include "trace/lane_math.h"

namespace spindle::SPINDLE_KERNEL_NS {

SPINDLE_HOT void groundHits(float height, RayHitPacket& packet) {
  // Only tfar and instance: nothing reads the rest of a ground hit's record (the decoder
  // takes the ground's normal from the ray's side), and each field more is a select over
  // 16 lanes of every packet.
  RayPacket& r = packet.ray;
  HitPacket& hit = packet.hit;
  for (int i = 0; i < N; ++i) {
    const float tg = (height - r.oz[i]) / r.dz[i];
    const bool ground = (r.valid[i] != 0) & (r.dz[i] != 0) & (tg > r.tnear[i]) & (tg < r.tfar[i]);
    r.tfar[i] = selectF(ground, tg, r.tfar[i]);
    hit.instance[i] = ground ? kGroundHit : hit.instance[i];
  }
}

SPINDLE_HOT void groundBlocks(float height, const RayPacket& __restrict rays, std::int32_t* __restrict occluded) {
  constexpr float kBlocked = -std::numeric_limits<float>::infinity();  // Embree's mark of an occluded ray
  for (int i = 0; i < N; ++i) {
    const float tg = (height - rays.oz[i]) / rays.dz[i];
    occluded[i] = (rays.valid[i] != 0) & ((rays.tfar[i] == kBlocked) | ((tg > rays.tnear[i]) & (tg < rays.tfar[i])));
  }
}

}  // namespace spindle::SPINDLE_KERNEL_NS
