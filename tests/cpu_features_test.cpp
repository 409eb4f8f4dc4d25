// cpu_features: the CPUID and XGETBV reading that picks the kernels' instruction set.
#include <gtest/gtest.h>

#include "support/cpu_features.h"

using namespace spindle;

// The CPUID reading that picks the kernels (clang 14 has no level names for
// __builtin_cpu_supports) agrees with GCC's own reading of the psABI levels.
TEST(CpuFeatures, AgreeWithTheCompilersReading) {
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
  __builtin_cpu_init();
  EXPECT_EQ(cpuFeatures().x86_64_v3, __builtin_cpu_supports("x86-64-v3") != 0);
  EXPECT_EQ(cpuFeatures().x86_64_v4, __builtin_cpu_supports("x86-64-v4") != 0);
  EXPECT_EQ(cpuFeatures().f16c, __builtin_cpu_supports("f16c") && __builtin_cpu_supports("avx"));
#else
  GTEST_SKIP() << "GCC's __builtin_cpu_supports levels are the reference";
#endif
  EXPECT_TRUE(!cpuFeatures().x86_64_v4 || cpuFeatures().x86_64_v3);
}
