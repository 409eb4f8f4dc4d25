#pragma once
// 16-wide ray packets in structure-of-arrays form: our own types, so that only
// embree_accel.cpp sees Embree's. A packet covers a 4x4 block of pixels.
#include <cstdint>
#include <limits>

namespace spindle {

constexpr int kPacketSize = 16;
constexpr unsigned kNoHit = std::numeric_limits<unsigned>::max();

struct alignas(64) RayPacket {
  float ox[kPacketSize], oy[kPacketSize], oz[kPacketSize];
  float dx[kPacketSize], dy[kPacketSize], dz[kPacketSize];
  float tnear[kPacketSize], tfar[kPacketSize];
  std::int32_t valid[kPacketSize];  // -1 = active lane, 0 = unused

  void setInactive(int i) {
    valid[i] = 0;
    ox[i] = oy[i] = oz[i] = 0;
    dx[i] = dy[i] = 0;
    dz[i] = 1;
    tnear[i] = 0;
    tfar[i] = -std::numeric_limits<float>::infinity();
  }
};

struct alignas(64) HitPacket {
  float t[kPacketSize], u[kPacketSize], v[kPacketSize];
  float ngx[kPacketSize], ngy[kPacketSize], ngz[kPacketSize];  // object space, unnormalised
  unsigned prim[kPacketSize], instance[kPacketSize];           // instance == kNoHit: miss
};

}  // namespace spindle
