// The kernels' entry point (kernels.h): a tile of a frame, block by block; each 4x4 block
// sample by sample: camera rays, the integrator, the film. Compiled once per instruction
// set (CMakeLists.txt); each build in its own namespace.
#include "trace/camera_rays.h"
#include "trace/film.h"
#include "trace/integrator.h"
#include "trace/kernels.h"

namespace spindle::SPINDLE_KERNEL_NS {

namespace {

SPINDLE_HOT void renderBlock(const TracerScene& s, const FrameData& f, int bx, int by, Integrator& integrator, Framebuffer& fb) {
  const PixelBlock pixels(s, f, bx, by);
  CameraRays camera(s, f, pixels);
  FilmBlock film(s, f, pixels);
  for (int sample = 0; sample < s.samples && !film.done(); ++sample) {
    RayHitPacket packet;
    camera.generate(sample, packet.ray);
    film.leaveOutDone(packet.ray);
    alignas(64) float radiance[3][N] = {};
    integrator.traceSample(packet, static_cast<std::uint32_t>(sample), pixels, radiance, film);
    film.addSample(sample, radiance);
  }
  film.writeTo(fb);
}

}  // namespace

void renderTile(const TracerScene& s, const FrameData& f, const TileRect& tile, Framebuffer& fb, FrameStats& stats) {
  const std::unique_ptr<Integrator> integrator = s.path ? makePathIntegrator(s, f, stats) : makeDirectIntegrator(s, f, stats);
  for (int by = tile.y0; by < tile.y1; by += kBlock)
    for (int bx = tile.x0; bx < tile.x1; bx += kBlock) renderBlock(s, f, bx, by, *integrator, fb);
}

}  // namespace spindle::SPINDLE_KERNEL_NS
