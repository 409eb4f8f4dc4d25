#pragma once
// For benchmarks only (tests/bench/embree_floor.cpp), outside the public API: every ray
// packet a frame casts, kept as it goes to Embree, and the same packets cast again
// through Embree alone, so that a benchmark can tell Embree's share of a frame from
// Spindle's. The kernels know nothing of it: EmbreeAccel keeps the packets of the
// threads that have a log set.
#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

#include "spindle/trace/renderer.h"
#include "trace/ray_packet.h"

namespace spindle {

struct PacketLog {
  std::vector<RayPacket> camera, shadow, secondary;
  enum Kind { kCamera, kShadow, kSecondary };
  void keep(Kind kind, const RayPacket& packet);
};

/// The log that EmbreeAccel's queries on this thread add to (none: nullptr).
PacketLog* packetLogOfThisThread();
/// Sets it for this thread while alive.
class ScopedPacketLog {
 public:
  explicit ScopedPacketLog(PacketLog* log);
  ~ScopedPacketLog();
  ScopedPacketLog(const ScopedPacketLog&) = delete;
  ScopedPacketLog& operator=(const ScopedPacketLog&) = delete;

 private:
  PacketLog* previous_;
};

struct RayLog {
  std::mutex mutex;
  PacketLog packets;
};

/// Renders `frame` and keeps every camera, shadow and mirror packet it cast.
std::unique_ptr<RayLog> captureRays(Renderer& renderer, int frame);
/// Casts the logged packets again through Embree alone, with the same threads and query
/// paths and nothing else; returns the seconds taken.
double replayRays(Renderer& renderer, int frame, const RayLog& log, std::uint64_t* rays = nullptr);

}  // namespace spindle
