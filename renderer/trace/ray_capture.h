#pragma once
// For benchmarks only (tests/bench/embree_floor.cpp), outside the public API: every ray
// packet a frame casts, kept as it goes to Embree, and the same packets cast again
// through Embree alone, so that a benchmark can tell Embree's share of a frame from
// Spindle's. Neither the kernels nor the frame loop know of it: the accelerator keeps
// the packets while a log is set on it (EmbreeAccel::setCapture).
#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

#include "spindle/trace/renderer.h"
#include "trace/ray_packet.h"

namespace spindle {

struct RayLog {
  enum Kind { kCamera, kShadow, kSecondary };
  std::mutex mutex;
  std::vector<RayPacket> camera, shadow, secondary;
  /// Keeps a copy of `packet` (any thread).
  void keep(Kind kind, const RayPacket& packet);
};

/// Renders `frame` and keeps every camera, shadow and mirror packet it cast.
std::unique_ptr<RayLog> captureRays(Renderer& renderer, int frame);
/// Casts the logged packets again through Embree alone, with the same threads and query
/// paths and nothing else; returns the seconds taken.
double replayRays(Renderer& renderer, int frame, const RayLog& log, std::uint64_t* rays = nullptr);

}  // namespace spindle
