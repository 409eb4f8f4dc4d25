#pragma once
// Arithmetic for lane loops: the loops over the 16 lanes of a packet that the kernels are
// made of. Each is straight-line code with selects, so that the compiler vectorises it;
// what a lane loop calls is always inlined (SPINDLE_LANE: no out-of-line copy is emitted,
// so no wide build's copy can be shared with the baseline code, tests/kernel_symbols.sh).
// The kernels call no glm function but plain accessors, for the same reason: their small
// vectors and matrices are these. The types are the same for every build; the functions
// are compiled once per instruction set, in its namespace.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

#include <glm/glm.hpp>
#if defined(__AVX512F__) || defined(__AVX2__)
#include <immintrin.h>
#endif

#include "trace/ray_packet.h"
#include "spindle/support/constants.h"

#ifndef SPINDLE_KERNEL_NS
#define SPINDLE_KERNEL_NS kernel_baseline
#endif

namespace spindle {

/// A 3-vector of the kernels.
struct V3 {
  float x, y, z;
};
/// 3x3 and 4x4 matrices, column-major as glm's (m[column][row]).
struct Mat3 {
  float m[3][3];
};
struct Mat4 {
  float m[4][4];
};

inline Mat3 toMat3(const glm::mat3& a) {
  return {{{a[0][0], a[0][1], a[0][2]}, {a[1][0], a[1][1], a[1][2]}, {a[2][0], a[2][1], a[2][2]}}};
}

/// The kernels' constants: kPi (support/constants.h) and its kin, in float.
inline constexpr float kPiF = static_cast<float>(kPi);
inline constexpr float kTwoPiF = static_cast<float>(2 * kPi);
inline constexpr float kInvPiF = static_cast<float>(1 / kPi);
inline constexpr float kInf = std::numeric_limits<float>::infinity();

}  // namespace spindle

namespace spindle::SPINDLE_KERNEL_NS {

constexpr int N = kPacketSize;

SPINDLE_LANE V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
SPINDLE_LANE V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
SPINDLE_LANE V3 operator*(float k, V3 a) { return {k * a.x, k * a.y, k * a.z}; }
SPINDLE_LANE float dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
SPINDLE_LANE V3 normalized(V3 a) { return (1.0f / std::sqrt(dot(a, a))) * a; }
SPINDLE_LANE V3 v3(const glm::vec3& v) { return {v.x, v.y, v.z}; }

/// M · v (glm's mat3 * vec3, operation for operation).
SPINDLE_LANE V3 operator*(const Mat3& M, V3 v) {
  return {M.m[0][0] * v.x + M.m[1][0] * v.y + M.m[2][0] * v.z, M.m[0][1] * v.x + M.m[1][1] * v.y + M.m[2][1] * v.z,
          M.m[0][2] * v.x + M.m[1][2] * v.y + M.m[2][2] * v.z};
}
/// M · (x, y, z, 1).
SPINDLE_LANE void transformPoint(const Mat4& M, float x, float y, float z, float out[4]) {
  for (int r = 0; r < 4; ++r) out[r] = M.m[0][r] * x + M.m[1][r] * y + M.m[2][r] * z + M.m[3][r];
}

inline bool finite3(float x, float y, float z) { return std::isfinite(x) && std::isfinite(y) && std::isfinite(z); }
/// Neither infinite nor NaN (std::isfinite does not vectorise).
SPINDLE_LANE bool finiteF(float x) { return std::abs(x) <= 3.40282347e38f; }

SPINDLE_LANE float maxOf(const float c[3]) { return std::max(c[0], std::max(c[1], c[2])); }

/// c ? a : b by bit masks: GCC turns some float selects (two on one condition) into
/// branches, which keep a lane loop from vectorising; this form stays a select.
SPINDLE_LANE float selectF(bool c, float a, float b) {
  const std::uint32_t m = 0u - static_cast<std::uint32_t>(c);
  return std::bit_cast<float>((std::bit_cast<std::uint32_t>(a) & m) | (std::bit_cast<std::uint32_t>(b) & ~m));
}

/// The lanes as bits (bit i: lane i) where a[i] != 0, and where a[i] == k: one compare
/// into a mask on AVX-512 (two and a movemask on AVX2); the loop's shifts and its
/// or-reduction cost more than the lanes' work of a small loop. Integers only: no
/// float's bits depend on the instruction set.
SPINDLE_LANE std::uint32_t laneBits(const std::int32_t a[N]) {
#if defined(__AVX512F__)
  static_assert(N == 16, "a packet in one register");
  return _mm512_test_epi32_mask(_mm512_loadu_si512(a), _mm512_loadu_si512(a));
#elif defined(__AVX2__)
  static_assert(N == 16, "a packet in two registers");
  const __m256i z = _mm256_setzero_si256();
  const __m256i lo = _mm256_cmpeq_epi32(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(a)), z);
  const __m256i hi = _mm256_cmpeq_epi32(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(a + 8)), z);
  const auto m = static_cast<std::uint32_t>(_mm256_movemask_ps(_mm256_castsi256_ps(lo))) |
                 static_cast<std::uint32_t>(_mm256_movemask_ps(_mm256_castsi256_ps(hi))) << 8;
  return ~m & 0xffffu;
#else
  std::uint32_t m = 0;
  for (int i = 0; i < N; ++i) m |= static_cast<std::uint32_t>(a[i] != 0) << i;
  return m;
#endif
}
SPINDLE_LANE std::uint32_t laneBitsEqual(const std::int32_t a[N], std::int32_t k) {
#if defined(__AVX512F__)
  return _mm512_cmpeq_epi32_mask(_mm512_loadu_si512(a), _mm512_set1_epi32(k));
#elif defined(__AVX2__)
  const __m256i kk = _mm256_set1_epi32(k);
  const __m256i lo = _mm256_cmpeq_epi32(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(a)), kk);
  const __m256i hi = _mm256_cmpeq_epi32(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(a + 8)), kk);
  return static_cast<std::uint32_t>(_mm256_movemask_ps(_mm256_castsi256_ps(lo))) |
         static_cast<std::uint32_t>(_mm256_movemask_ps(_mm256_castsi256_ps(hi))) << 8;
#else
  std::uint32_t m = 0;
  for (int i = 0; i < N; ++i) m |= static_cast<std::uint32_t>(a[i] == k) << i;
  return m;
#endif
}

/// The power heuristic's weight (β = 2) of a strategy of density a against one of b.
SPINDLE_LANE float powerHeuristic(float a, float b) {
  const float r = b / a;
  return selectF(a > 0, 1 / (1 + r * r), 0.0f);
}

/// x^y for x in [0, 1] and y >= 0, as 2^(y·log2 x), in plain float arithmetic and bit
/// operations (relative error about 1e-6 for the lobe's exponents): libm's powf picks
/// FMA or non-FMA code by the CPU, and frames must be the same bits on every machine.
SPINDLE_LANE float powPlain(float x, float y) {
  const bool tiny = !(x > 1.17549435e-38f);  // 0 (or a denormal) to a power
  std::uint32_t bits = std::bit_cast<std::uint32_t>(x);
  int exponent = static_cast<int>((bits >> 23) & 255u) - 127;
  bits = (bits & 0x007fffffu) | 0x3f800000u;
  float m = std::bit_cast<float>(bits);  // x = m · 2^exponent, m in [1, 2)
  const bool high = m > 1.41421356f;
  m = high ? m * 0.5f : m;
  exponent += high ? 1 : 0;
  // ln m = 2 atanh(t), t = (m - 1)/(m + 1), |t| < 0.172: the series to t⁹.
  const float t = (m - 1) / (m + 1), t2 = t * t;
  const float ln = 2 * t * (1 + t2 * (1.0f / 3 + t2 * (1.0f / 5 + t2 * (1.0f / 7 + t2 * (1.0f / 9)))));
  float e = y * (static_cast<float>(exponent) + ln * 1.44269504088896341f);  // y·log2 x <= 0
  const bool under = !(e > -126);  // NaN too
  e = e > 0 ? 0.0f : e;            // x = 1 within rounding
  e = selectF(under, -126.5f, e);  // keeps the conversions below in range; the result is 0
  // 2^e = 2^i · √2 · e^(g), g = (f - 1/2)·ln 2, |g| <= 0.347: the series to g⁷.
  const int i = static_cast<int>(e) - (static_cast<float>(static_cast<int>(e)) > e ? 1 : 0);  // floor
  const float g = (e - static_cast<float>(i) - 0.5f) * 0.693147180559945309f;
  const float eg = 1 + g * (1 + g * (0.5f + g * (1.0f / 6 + g * (1.0f / 24 + g * (1.0f / 120 + g * (1.0f / 720 + g * (1.0f / 5040)))))));
  const float scale = std::bit_cast<float>(static_cast<std::uint32_t>(i + 127) << 23);
  const float r = scale * (1.41421356237309505f * eg);
  return selectF(tiny, y > 0 ? 0.0f : 1.0f, selectF(under, 0.0f, r));
}

/// cos and sin of 2π·u for u in [0, 1): a quadrant, then Taylor series to the 11th power
/// on [0, π/2) (error under 1e-7), in plain float arithmetic: cheaper than libm's, and the
/// same bits on every CPU (libm picks its code by the CPU, FMA or not).
struct CosSin {
  float c, s;
};
SPINDLE_LANE CosSin cosSin2Pi(float u) {
  const float x4 = 4 * u;
  const int whole = static_cast<int>(x4), q = whole & 3;
  const float t = (x4 - static_cast<float>(whole)) * 1.57079632679489662f, t2 = t * t;
  const float s = t * (1 + t2 * (-1.0f / 6 + t2 * (1.0f / 120 + t2 * (-1.0f / 5040 + t2 * (1.0f / 362880 + t2 * (-1.0f / 39916800))))));
  const float c = 1 + t2 * (-0.5f + t2 * (1.0f / 24 + t2 * (-1.0f / 720 + t2 * (1.0f / 40320 + t2 * (-1.0f / 3628800 + t2 * (1.0f / 479001600))))));
  // Quadrants 0-3: (c, s), (-s, c), (-c, -s), (s, -c).
  const bool odd = (q & 1) != 0;
  const float cq = odd ? s : c, sq = odd ? c : s;
  return {((q == 1) | (q == 2)) ? -cq : cq, q >= 2 ? -sq : sq};
}

/// atan2(y, x) in (-π, π], in plain float arithmetic (error under 1e-7 rad): the same
/// bits on every CPU, as cosSin2Pi. atan on [0, 1] by one reduction (atan t = π/6 +
/// atan((√3 t - 1)/(t + √3)) above tan 15°), then its series to the 11th power.
SPINDLE_LANE float atan2Plain(float y, float x) {
  const float ax = std::abs(x), ay = std::abs(y);
  const float hi = std::max(ax, ay), lo = std::min(ax, ay);
  float t = hi > 0 ? lo / hi : 0.0f;
  const bool reduce = t > 0.267949192f;
  t = reduce ? (1.73205081f * t - 1) / (t + 1.73205081f) : t;
  const float t2 = t * t;
  float r = t * (1 + t2 * (-1.0f / 3 + t2 * (1.0f / 5 + t2 * (-1.0f / 7 + t2 * (1.0f / 9 + t2 * (-1.0f / 11))))));
  r = reduce ? r + 0.523598776f : r;
  r = ay > ax ? 1.57079633f - r : r;
  r = x < 0 ? 3.14159265f - r : r;
  return y < 0 ? -r : r;
}

/// acos(z) for z in [-1, 1], as atan2Plain(√(1 - z²), z).
SPINDLE_LANE float acosPlain(float z) { return atan2Plain(std::sqrt(std::max(0.0f, 1 - z * z)), z); }

/// Duff et al.'s branch-free orthonormal basis (t, b) around the unit vector n.
struct Basis {
  V3 t, b;
};
SPINDLE_LANE Basis basisAround(V3 n) {
  const float sign = std::copysign(1.0f, n.z), a = -1.0f / (sign + n.z), bb = n.x * n.y * a;
  return {{1 + sign * n.x * n.x * a, sign * bb, -sign * n.x}, {bb, sign + n.y * n.y * a, -n.y}};
}

}  // namespace spindle::SPINDLE_KERNEL_NS
