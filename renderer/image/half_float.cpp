#include "image/half_float.h"

#include <immintrin.h>

#include <Imath/half.h>

#include "support/cpu_features.h"

namespace spindle {

namespace {

void withImath(const float* in, size_t n, std::uint16_t* out) {
  for (size_t i = 0; i < n; ++i) out[i] = imath_float_to_half(in[i]);
}

__attribute__((target("avx,f16c"))) void withF16c(const float* in, size_t n, std::uint16_t* out) {
  size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    const __m256 v = _mm256_loadu_ps(in + i);
    if (_mm256_movemask_ps(_mm256_cmp_ps(v, v, _CMP_UNORD_Q))) {
      withImath(in + i, 8, out + i);  // NaN: Imath's payload, as on any other machine
      continue;
    }
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + i), _mm256_cvtps_ph(v, _MM_FROUND_TO_NEAREST_INT));
  }
  withImath(in + i, n - i, out + i);
}

}  // namespace

bool halvesUseF16c() { return cpuFeatures().f16c; }

void floatsToHalves(const float* in, size_t n, std::uint16_t* out) {
  if (halvesUseF16c()) withF16c(in, n, out);
  else withImath(in, n, out);
}

}  // namespace spindle
