#pragma once
/// Random numbers as pure functions of their coordinates: every sample's numbers come
/// from a hash of (seed, frame, pixel, sample index, dimension), so no pixel depends on
/// thread count, tile order or which other frames a process rendered.
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

namespace spindle {

/// A 64-bit finaliser (splitmix64): a bijection that mixes every input bit.
constexpr std::uint64_t mix64(std::uint64_t x) {
  x ^= x >> 30;
  x *= 0xbf58476d1ce4e5b9ull;
  x ^= x >> 27;
  x *= 0x94d049bb133111ebull;
  x ^= x >> 31;
  return x;
}

constexpr std::uint64_t hashCoords(std::uint64_t a, std::uint64_t b) { return mix64(a ^ mix64(b + 0x9e3779b97f4a7c15ull)); }
constexpr std::uint64_t hashCoords(std::uint64_t a, std::uint64_t b, std::uint64_t c) { return hashCoords(hashCoords(a, b), c); }
constexpr std::uint64_t hashCoords(std::uint64_t a, std::uint64_t b, std::uint64_t c, std::uint64_t d) {
  return hashCoords(hashCoords(a, b, c), d);
}

/// Vose's alias table for the distribution weights / total: slot k of n is picked with
/// chance 1/n and keeps k with chance keep[k], else gives alias[k]. The same integer and
/// float operations in the same order on every machine.
void buildAliasTable(const std::vector<double>& weights, double total, std::vector<float>& keep, std::vector<std::uint32_t>& alias);

/// A uniform float in [0, 1) from 24 bits of a hash.
inline float hashToFloat(std::uint64_t h) { return static_cast<float>(h >> 40) * (1.0f / 16777216.0f); }

/// The path integrator's numbers: a Sobol sequence, Owen-scrambled and shuffled per
/// "pad" of four dimensions (Burley, "Practical Hash-based Owen Scrambling", JCGT 2020).
/// Each pad (a bounce's BSDF sample, a light's sample at a bounce...) gets its own seed,
/// so pads are independent while the four dimensions of one pad stay stratified
/// together; point `index` of a pad is sample `index` of the pixel. Integer-only: the
/// same bits everywhere. Always inlined: the per-ISA kernels call it (ray_packet.h).
namespace sobol {

/// Direction numbers of the first four Sobol dimensions (Joe and Kuo's table: dimension
/// 1 is van der Corput's; then s = 1, 2, 3 with a = 0, 1, 1 and m = {1}, {1, 3}, {1, 3, 1}),
/// as tables of the XOR of the numbers that each byte of an index selects, bit-reversed:
/// a point is four lookups per dimension (the shuffled indices have all 32 bits in use).
/// Dimension 0 needs none: its point is the index reversed.
struct Tables {
  std::uint32_t byte[3][4][256];  // [dimension - 1][byte of the index][its value]
};
constexpr Tables makeTables() {
  std::uint32_t v[4][32] = {};
  const int s[4] = {0, 1, 2, 3}, a[4] = {0, 0, 1, 1};
  const std::uint32_t m[4][3] = {{0, 0, 0}, {1, 0, 0}, {1, 3, 0}, {1, 3, 1}};
  for (int i = 0; i < 32; ++i) v[0][i] = 1u << (31 - i);
  for (int d = 1; d < 4; ++d) {
    for (int i = 0; i < s[d]; ++i) v[d][i] = m[d][i] << (31 - i);
    for (int i = s[d]; i < 32; ++i) {
      std::uint32_t x = v[d][i - s[d]] ^ (v[d][i - s[d]] >> s[d]);
      for (int k = 1; k < s[d]; ++k) x ^= ((a[d] >> (s[d] - 1 - k)) & 1u) ? v[d][i - k] : 0u;
      v[d][i] = x;
    }
  }
  Tables t{};
  for (int d = 1; d < 4; ++d)
    for (int b = 0; b < 4; ++b)
      for (int value = 0; value < 256; ++value) {
        std::uint32_t x = 0;
        for (int bit = 0; bit < 8; ++bit)
          if (value & (1 << bit)) x ^= v[d][8 * b + bit];
        std::uint32_t r = 0;  // stored bit-reversed: what the scramble works on (see pad)
        for (int bit = 0; bit < 32; ++bit) r |= ((x >> bit) & 1u) << (31 - bit);
        t.byte[d - 1][b][value] = r;
      }
  return t;
}
inline constexpr Tables kTables = makeTables();

/// The Sobol point `index` in dimension dim (1-3), as 32 bits of a fraction, bit-reversed.
/// (Dimension 0, van der Corput's, is the index reversed: no table.)
__attribute__((always_inline)) inline std::uint32_t reversedPoint(std::uint32_t index, int dim) {
  const auto& t = kTables.byte[dim - 1];
  return t[0][index & 255u] ^ t[1][(index >> 8) & 255u] ^ t[2][(index >> 16) & 255u] ^ t[3][index >> 24];
}

__attribute__((always_inline)) inline std::uint32_t reverseBits(std::uint32_t x) {
  x = ((x >> 1) & 0x55555555u) | ((x & 0x55555555u) << 1);
  x = ((x >> 2) & 0x33333333u) | ((x & 0x33333333u) << 2);
  x = ((x >> 4) & 0x0f0f0f0fu) | ((x & 0x0f0f0f0fu) << 4);
  x = ((x >> 8) & 0x00ff00ffu) | ((x & 0x00ff00ffu) << 8);
  return (x >> 16) | (x << 16);
}

/// The Laine-Karras hash (with Vegdahl's better constants) of bit-reversed x: on the
/// reversed bits, a nested uniform (Owen) scramble of x from the high bit down, so that
/// owen(x) = reverseBits(laineKarras(reverseBits(x), seed)).
__attribute__((always_inline)) inline std::uint32_t laineKarras(std::uint32_t x, std::uint32_t seed) {
  x ^= x * 0x3d20adeau;
  x += seed;
  x *= (seed >> 16) | 1u;
  x ^= x * 0x05526c56u;
  x ^= x * 0x53a22864u;
  return x;
}

/// A 32-bit integer hash (Wellons' lowbias32): one pad's seed per dimension.
__attribute__((always_inline)) inline std::uint32_t hash32(std::uint32_t x) {
  x ^= x >> 16;
  x *= 0x7feb352du;
  x ^= x >> 15;
  x *= 0x846ca68bu;
  x ^= x >> 16;
  return x;
}

/// Point `index` of the pad with this seed: its first D (at most 4) dimensions in [0, 1).
struct Pad {
  float u[4];
};
/// A pad's 64-bit seed folded to the 32 bits that pads use: lane loops fold their seeds
/// in a loop of their own, so that the pads' (32-bit) arithmetic vectorises.
__attribute__((always_inline)) inline std::uint32_t foldSeed(std::uint64_t seed) {
  return static_cast<std::uint32_t>(seed ^ (seed >> 32));
}
template <int D = 4>
__attribute__((always_inline)) inline Pad padFolded(std::uint32_t index, std::uint32_t s) {
  static_assert(D >= 1 && D <= 4);
  // Dimension d's point is owen(sobol(shuffled, d), seed_d), shuffled = owen(index, s),
  // computed with the reversals that cancel left out: Sobol's dimension 0 is the index
  // reversed, and the tables hold the other dimensions reversed.
  const std::uint32_t shuffled = reverseBits(laineKarras(reverseBits(index), s));
  auto seedOf = [s](int d) __attribute__((always_inline)) { return hash32(s + 0x9e3779b9u * static_cast<std::uint32_t>(d + 1)); };
  auto unit = [](std::uint32_t reversed) __attribute__((always_inline)) { return static_cast<float>(reverseBits(reversed) >> 8) * (1.0f / 16777216.0f); };
  Pad p{};
  p.u[0] = unit(laineKarras(shuffled, seedOf(0)));
#pragma GCC unroll 4  // whole, so that the lane loops that call it vectorise
  for (int d = 1; d < D; ++d) p.u[d] = unit(laineKarras(reversedPoint(shuffled, d), seedOf(d)));
  return p;
}
template <int D = 4>
__attribute__((always_inline)) inline Pad pad(std::uint32_t index, std::uint64_t seed) {
  return padFolded<D>(index, foldSeed(seed));
}

}  // namespace sobol

/// Sample `s` of `n` of Kensler's correlated multi-jittered pattern `pattern`
/// ("Correlated Multi-Jittered Sampling", Pixar 2013): stratified in 2D and in each axis.
glm::vec2 correlatedMultiJitter(std::uint32_t s, std::uint32_t n, std::uint32_t pattern);

}  // namespace spindle
