#pragma once
// render.integrator: path. Unidirectional path tracing of one 4x4 block's sample: the
// lanes of a packet bounce together, one packet per bounce (a wavefront of 16 paths),
// with next-event estimation (each area light and the emitters at every vertex; one of
// the point and directional lights and the sky, picked), multiple importance sampling
// against the BSDF, and Russian roulette. Compiled once per instruction set, as packet_tracer.cpp.
#include <cstdint>

#include "trace/surface_packet.h"

namespace spindle::SPINDLE_KERNEL_NS {

class PathTracer {
 public:
  PathTracer(const TracerScene& s, const FrameData& f, FrameStats& stats);

  /// Sample `sample` of the lanes' pixels, from their camera rays: adds each lane's
  /// radiance, and the camera hits' coverage and AOVs to `first`.
  void trace(RayHitPacket& camera, std::uint32_t sample, const std::uint64_t pixelKey[N], float radiance[3][N],
             PixelSums& first);

 private:
  struct Paths;
  void emitted(const RayPacket& rays, const SurfacePacket& sp, int depth, Paths& p, float radiance[3][N]) const;
  void lightSamples(const SurfacePacket& sp, int depth, std::uint32_t sample, Paths& p, float radiance[3][N]);
  struct LightLanes;
  void pickedLight(const SurfacePacket& sp, int depth, std::uint32_t sample, Paths& p, LightLanes& picks) const;
  bool scatter(const SurfacePacket& sp, int depth, std::uint32_t sample, Paths& __restrict p, RayPacket& __restrict next) const;
  template <class SampleLane>
  void nextEvent(const SurfacePacket& sp, const Paths& p, bool indirect, float n, SampleLane&& sampleLane, float radiance[3][N]);
  float envPdf(float dz, int side) const;
  void envHalves(int side, float& up, float& low) const;

  const TracerScene& s_;
  const FrameData& f_;
  FrameStats& stats_;
  SurfaceDecoder decoder_;
  // The sky as a light: its luminance is a + c·z above the horizon and a below.
  float envA_ = 0, envC_ = 0;
};

}  // namespace spindle::SPINDLE_KERNEL_NS
