#pragma once
// Which build of the shading kernels (packet_tracer.cpp) this CPU runs.
#include <string>

#include "trace/packet_tracer.h"

namespace spindle {

struct ShadingKernel {
  std::string isa;  // "baseline", "avx2" or "avx512"
  TraceBlockFn traceBlock = nullptr;
};

/// The kernel for `isa`: a name from supportedShadingIsas(), or "auto" for the widest
/// one this CPU runs. Throws RenderError for a name this binary or CPU lacks.
ShadingKernel selectShadingKernel(const std::string& isa);

}  // namespace spindle
