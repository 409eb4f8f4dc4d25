#include "support/cpu_features.h"

#if defined(__x86_64__)
#include <cpuid.h>
#endif

namespace spindle {

namespace {

#if defined(__x86_64__)
bool bit(unsigned value, int n) { return (value >> n) & 1u; }

CpuFeatures read() {
  CpuFeatures f;
  unsigned a = 0, b = 0, c1 = 0, d = 0;
  if (!__get_cpuid(1, &a, &b, &c1, &d)) return f;
  unsigned b7 = 0, c7 = 0, d7 = 0, a7 = 0;
  __get_cpuid_count(7, 0, &a7, &b7, &c7, &d7);
  unsigned ax = 0, bx = 0, cx = 0, dx = 0;
  __get_cpuid(0x80000001u, &ax, &bx, &cx, &dx);
  // The operating system saves the wide registers (XGETBV's XCR0), not only the CPU has them.
  unsigned xcr0 = 0;
  if (bit(c1, 27)) {  // OSXSAVE
    unsigned hi = 0;
    __asm__("xgetbv" : "=a"(xcr0), "=d"(hi) : "c"(0));
  }
  const bool ymm = (xcr0 & 0x6u) == 0x6u, zmm = ymm && (xcr0 & 0xe0u) == 0xe0u;
  const bool v2 = bit(c1, 0) && bit(c1, 9) && bit(c1, 13) && bit(c1, 19) && bit(c1, 20) && bit(c1, 23) && bit(cx, 0);
  f.f16c = ymm && bit(c1, 28) && bit(c1, 29);
  f.x86_64_v3 = v2 && f.f16c && bit(c1, 12) && bit(c1, 22) && bit(c1, 26) && bit(b7, 3) && bit(b7, 5) && bit(b7, 8) &&
                bit(cx, 5);
  f.x86_64_v4 = f.x86_64_v3 && zmm && bit(b7, 16) && bit(b7, 17) && bit(b7, 28) && bit(b7, 30) && bit(b7, 31);
  return f;
}
#else
CpuFeatures read() { return {}; }
#endif

}  // namespace

const CpuFeatures& cpuFeatures() {
  static const CpuFeatures features = read();
  return features;
}

}  // namespace spindle
