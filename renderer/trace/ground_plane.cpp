// ground_plane.h's lane loops, in selects so that they vectorise. Compiled once per
// instruction set (CMakeLists.txt); each build in its own namespace.
#include "trace/ground_plane.h"

#include <limits>

#include "trace/lane_math.h"

namespace spindle::SPINDLE_KERNEL_NS {

void groundHits(float height, RayHitPacket& packet) {
  RayPacket& r = packet.ray;
  HitPacket& hit = packet.hit;
  for (int i = 0; i < N; ++i) {
    const float tg = (height - r.oz[i]) / r.dz[i];
    const bool ground = (r.valid[i] != 0) & (r.dz[i] != 0) & (tg > r.tnear[i]) & (tg < r.tfar[i]);
    r.tfar[i] = selectF(ground, tg, r.tfar[i]);
    hit.instance[i] = ground ? kGroundHit : hit.instance[i];
    hit.geom[i] = ground ? 0u : hit.geom[i], hit.prim[i] = ground ? 0u : hit.prim[i];
    hit.ngx[i] = selectF(ground, 0.0f, hit.ngx[i]), hit.ngy[i] = selectF(ground, 0.0f, hit.ngy[i]);
    hit.ngz[i] = selectF(ground, 1.0f, hit.ngz[i]);
    hit.u[i] = selectF(ground, 0.0f, hit.u[i]), hit.v[i] = selectF(ground, 0.0f, hit.v[i]);
  }
}

void groundBlocks(float height, const RayPacket& __restrict rays, std::int32_t* __restrict occluded) {
  for (int i = 0; i < N; ++i) {
    const float tg = (height - rays.oz[i]) / rays.dz[i];
    occluded[i] |= (rays.valid[i] != 0) & (tg > rays.tnear[i]) & (tg < rays.tfar[i]);
  }
}

}  // namespace spindle::SPINDLE_KERNEL_NS
