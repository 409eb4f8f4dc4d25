#pragma once
// What this x86-64 CPU (and its operating system) can run, read from CPUID and XCR0 the
// way the psABI defines its levels. GCC's __builtin_cpu_supports("x86-64-v3") says the
// same, but clang 14 knows neither the level names nor "f16c": one definition here
// serves both compilers.
namespace spindle {

struct CpuFeatures {
  bool x86_64_v3 = false;  ///< AVX, AVX2, BMI1/2, F16C, FMA, LZCNT, MOVBE (and v2), YMM state enabled
  bool x86_64_v4 = false;  ///< v3 and AVX-512 F/BW/CD/DQ/VL, ZMM state enabled
  bool f16c = false;       ///< F16C and AVX with YMM state enabled
};

/// This CPU's, read once.
const CpuFeatures& cpuFeatures();

}  // namespace spindle
