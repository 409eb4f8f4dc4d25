#pragma once
// The integrators: what light a packet of camera rays brings back. `direct`
// (direct_integrator.cpp: lights, shadows, mirrors) and `path` (path_integrator.cpp: light
// that bounces between surfaces) behind one interface, called once per sample with the
// block's camera rays. Compiled once per instruction set, as the rest of the kernels.
#include <cstdint>
#include <memory>

#include "trace/camera_rays.h"
#include "trace/film.h"

namespace spindle::SPINDLE_KERNEL_NS {

class Integrator {
 public:
  virtual ~Integrator() = default;
  /// Sample `sample` of the block's pixels, from their camera rays (inactive lanes take
  /// none): adds each lane's radiance, and tells the film what the camera rays hit.
  virtual void traceSample(RayHitPacket& camera, std::uint32_t sample, const PixelBlock& pixels, float radiance[3][N],
                           FilmBlock& film) = 0;
};

/// render.integrator: direct / path. The integrator counts the rays it casts in `stats`.
std::unique_ptr<Integrator> makeDirectIntegrator(const TracerScene& s, const FrameData& f, FrameStats& stats);
std::unique_ptr<Integrator> makePathIntegrator(const TracerScene& s, const FrameData& f, FrameStats& stats);

}  // namespace spindle::SPINDLE_KERNEL_NS
