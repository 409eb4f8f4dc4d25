// Runtime choice of the kernels' instruction set. The kernels (kernels.h) are built
// once for baseline x86-64 and, where the compiler can, for x86-64-v3 (AVX2) and
// x86-64-v4 (AVX-512); the 16-lane loops run 4, 8 or 16 lanes per instruction. No build
// uses fused multiply-adds or reassociation, so all of them give the same bits.
#include "trace/shading_isa.h"

#include <vector>

#include "support/cpu_features.h"
#include "spindle/error.h"
#include "spindle/trace/renderer.h"

namespace spindle {

namespace {

struct KernelBuild {
  const char* isa;
  RenderTileFn renderTile;
  decltype(GroundPlane::nearestHits) groundHits;
  decltype(GroundPlane::blockedRays) groundBlocks;
  bool (*runsHere)();
};

bool always() { return true; }
#if defined(SPINDLE_HAVE_KERNEL_AVX2)
bool hasX86v3() { return cpuFeatures().x86_64_v3; }
#endif
#if defined(SPINDLE_HAVE_KERNEL_AVX512)
bool hasX86v4() { return cpuFeatures().x86_64_v4; }
#endif

// Narrowest first.
const KernelBuild kBuilds[] = {
    {"baseline", kernel_baseline::renderTile, kernel_baseline::groundHits, kernel_baseline::groundBlocks, always},
#if defined(SPINDLE_HAVE_KERNEL_AVX2)
    {"avx2", kernel_avx2::renderTile, kernel_avx2::groundHits, kernel_avx2::groundBlocks, hasX86v3},
#endif
#if defined(SPINDLE_HAVE_KERNEL_AVX512)
    {"avx512", kernel_avx512::renderTile, kernel_avx512::groundHits, kernel_avx512::groundBlocks, hasX86v4},
#endif
};

}  // namespace

std::vector<std::string> supportedShadingIsas() {
  std::vector<std::string> names;
  for (const KernelBuild& b : kBuilds)
    if (b.runsHere()) names.push_back(b.isa);
  return names;
}

ShadingKernel selectShadingKernel(const std::string& isa) {
  const KernelBuild* chosen = nullptr;
  std::string known;
  for (const KernelBuild& b : kBuilds) {
    if (!b.runsHere()) continue;
    known += std::string(known.empty() ? "" : ", ") + b.isa;
    if (isa == "auto" || isa == b.isa) chosen = &b;
  }
  if (!chosen)
    throw RenderError("shading ISA '" + isa + "' is not available on this CPU or in this build (available: auto, " + known + ")");
  return {chosen->isa, chosen->renderTile, chosen->groundHits, chosen->groundBlocks};
}

}  // namespace spindle
