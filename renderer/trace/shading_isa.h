#pragma once
// Which build of Spindle's kernels (kernels.h) this CPU runs.
#include <string>

#include "trace/ground_plane.h"
#include "trace/kernels.h"

namespace spindle {

struct ShadingKernel {
  std::string isa;  // "baseline", "avx2" or "avx512"
  RenderTileFn renderTile = nullptr;
  decltype(GroundPlane::nearestHits) groundHits = nullptr;  // the accelerator's ground pass, of the same build
  decltype(GroundPlane::blockedRays) groundBlocks = nullptr;
};

/// The kernel for `isa`: a name from supportedShadingIsas(), or "auto" for the widest
/// one this CPU runs. Throws RenderError for a name this binary or CPU lacks.
ShadingKernel selectShadingKernel(const std::string& isa);

}  // namespace spindle
