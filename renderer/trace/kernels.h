#pragma once
// The entry point of Spindle's own kernels (camera rays, hit decoding, the integrators,
// the film): renders one tile of a frame. The kernels are compiled once per instruction
// set, each build in its own namespace (CMakeLists.txt); shading_isa.cpp picks one per
// CPU. Every build computes the same IEEE operations in the same order, so the bits agree.
#include "trace/frame_data.h"
#include "trace/tracer_scene.h"
#include "spindle/image/framebuffer.h"
#include "spindle/trace/renderer.h"

namespace spindle {

constexpr int kBlock = 4;  // a packet of rays covers kBlock x kBlock pixels

/// The pixels [x0, x1) x [y0, y1) of a frame; x0 and y0 multiples of kBlock.
struct TileRect {
  int x0, y0, x1, y1;
};

using RenderTileFn = void (*)(const TracerScene& scene, const FrameData& frame, const TileRect& tile, Framebuffer& fb,
                              FrameStats& stats);
#define SPINDLE_DECLARE_KERNEL(ns)                                                                                      \
  namespace ns {                                                                                                       \
  void renderTile(const TracerScene& scene, const FrameData& frame, const TileRect& tile, Framebuffer& fb, FrameStats& stats); \
  }
SPINDLE_DECLARE_KERNEL(kernel_baseline)
SPINDLE_DECLARE_KERNEL(kernel_avx2)
SPINDLE_DECLARE_KERNEL(kernel_avx512)
#undef SPINDLE_DECLARE_KERNEL

}  // namespace spindle
