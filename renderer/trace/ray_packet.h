#pragma once
// 16-wide ray packets in structure-of-arrays form. The fields mirror Embree's RTCRay16
// and RTCHit16 (checked by static_asserts in embree_accel.cpp), so packets go to Embree
// in place, without a copy; only embree_accel.cpp sees Embree's own types. A packet
// covers a 4x4 block of pixels.
#include <cstdint>
#include <limits>

namespace spindle {

// The kernels for wider CPUs include this header too: an out-of-line copy of a member
// emitted there (a weak symbol) could be the one the linker keeps for the baseline code.
// Always inlined, none is emitted (tests/kernel_symbols.sh checks). SPINDLE_LANE marks
// what the kernels' lane loops call (lane_math.h): inlined into them, they vectorise.
#define SPINDLE_LANE __attribute__((always_inline)) inline
#define SPINDLE_LANE_LAMBDA __attribute__((always_inline))
// SPINDLE_HOT marks the code every packet runs (camera rays, the accelerator's calls, the
// decoder, the direct integrator's light loop, the film): GCC and Clang put it in one
// section (.text.hot), close together, where its lines and the accelerator's meet less in
// the instruction cache. Measured on the benchmark's direct frame: 3.5% faster than the
// same code laid out by file.
#define SPINDLE_HOT __attribute__((hot))

constexpr int kPacketSize = 16;
constexpr unsigned kNoHit = std::numeric_limits<unsigned>::max();
/// HitPacket::instance of a hit on the ground plane (EmbreeAccel::setGround).
constexpr unsigned kGroundHit = kNoHit - 1;

struct alignas(64) RayPacket {
  float ox[kPacketSize], oy[kPacketSize], oz[kPacketSize], tnear[kPacketSize];
  float dx[kPacketSize], dy[kPacketSize], dz[kPacketSize], time[kPacketSize];
  float tfar[kPacketSize];  // after an intersection: the distance to the hit
  std::uint32_t mask[kPacketSize];
  std::int32_t valid[kPacketSize];  // Embree's ray id field, used as the lane mask: -1 active, 0 unused
  std::uint32_t flags[kPacketSize];

  SPINDLE_LANE RayPacket() {
    for (int i = 0; i < kPacketSize; ++i) {
      time[i] = 0;
      mask[i] = ~0u;
      flags[i] = 0;
    }
  }
  SPINDLE_LANE void setInactive(int i) {
    valid[i] = 0;
    ox[i] = oy[i] = oz[i] = 0;
    dx[i] = dy[i] = 0;
    dz[i] = 1;
    tnear[i] = 0;
    tfar[i] = -std::numeric_limits<float>::infinity();
  }
};

struct alignas(64) HitPacket {
  float ngx[kPacketSize], ngy[kPacketSize], ngz[kPacketSize];  // object space, unnormalised
  float u[kPacketSize], v[kPacketSize];
  unsigned prim[kPacketSize], geom[kPacketSize];
  unsigned instance[kPacketSize];  // the object's instance; kGroundHit: the ground; kNoHit: a miss (or an unused lane)
};

/// A packet and its hits, laid out as Embree's RTCRayHit16.
struct alignas(64) RayHitPacket {
  RayPacket ray;
  HitPacket hit;
};

}  // namespace spindle
