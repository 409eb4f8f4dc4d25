#include <cmath>
#include <vector>

#include "trace/sampling.h"

namespace spindle {

namespace {
// Kensler's hash-based permutation of [0, l) (the paper's permute()).
std::uint32_t permute(std::uint32_t i, std::uint32_t l, std::uint32_t p) {
  std::uint32_t w = l - 1;
  w |= w >> 1;
  w |= w >> 2;
  w |= w >> 4;
  w |= w >> 8;
  w |= w >> 16;
  do {
    i ^= p;
    i *= 0xe170893d;
    i ^= p >> 16;
    i ^= (i & w) >> 4;
    i ^= p >> 8;
    i *= 0x0929eb3f;
    i ^= p >> 23;
    i ^= (i & w) >> 1;
    i *= 1 | p >> 27;
    i *= 0x6935fa69;
    i ^= (i & w) >> 11;
    i *= 0x74dcb303;
    i ^= (i & w) >> 2;
    i *= 0x9e501cc3;
    i ^= (i & w) >> 2;
    i *= 0xc860a3df;
    i &= w;
    i ^= i >> 5;
  } while (i >= l);
  return (i + p) % l;
}

float randFloat(std::uint32_t i, std::uint32_t p) {
  i ^= p;
  i ^= i >> 17;
  i ^= i >> 10;
  i *= 0xb36534e5;
  i ^= i >> 12;
  i ^= i >> 21;
  i *= 0x93fc4795;
  i ^= 0xdf6e307f;
  i ^= i >> 17;
  i *= 1 | p >> 18;
  return static_cast<float>(i >> 8) * (1.0f / 16777216.0f);
}
}  // namespace

glm::vec2 correlatedMultiJitter(std::uint32_t s, std::uint32_t n, std::uint32_t pattern) {
  const std::uint32_t m = static_cast<std::uint32_t>(std::sqrt(static_cast<double>(n)));
  const std::uint32_t rows = (n + m - 1) / m;
  s = permute(s, n, pattern * 0x51633e2d);
  const std::uint32_t sx = permute(s % m, m, pattern * 0x68bc21eb);
  const std::uint32_t sy = permute(s / m, rows, pattern * 0x02e5be93);
  const float jx = randFloat(s, pattern * 0x967a889b);
  const float jy = randFloat(s, pattern * 0x368cc8b7);
  return {(static_cast<float>(s % m) + (static_cast<float>(sy) + jx) / static_cast<float>(rows)) / static_cast<float>(m),
          (static_cast<float>(s / m) + (static_cast<float>(sx) + jy) / static_cast<float>(m)) / static_cast<float>(rows)};
}

/// Vose's alias table for the distribution weights / total: the same integer and float
/// operations in the same order on every machine.
void buildAliasTable(const std::vector<double>& weights, double total, std::vector<float>& keep, std::vector<std::uint32_t>& alias) {
  const size_t n = weights.size();
  std::vector<double> scaled(n);
  std::vector<std::uint32_t> small, large;
  for (size_t k = 0; k < n; ++k) {
    scaled[k] = weights[k] * static_cast<double>(n) / total;
    (scaled[k] < 1 ? small : large).push_back(static_cast<std::uint32_t>(k));
  }
  keep.assign(n, 1.0f);
  alias.resize(n);
  for (size_t k = 0; k < n; ++k) alias[k] = static_cast<std::uint32_t>(k);
  while (!small.empty() && !large.empty()) {
    const std::uint32_t s = small.back(), l = large.back();
    small.pop_back();
    keep[s] = static_cast<float>(scaled[s]);
    alias[s] = l;
    scaled[l] -= 1 - scaled[s];
    if (scaled[l] < 1) {
      large.pop_back();
      small.push_back(l);
    }
  }
  // What is left holds (within rounding) exactly one slot's worth: kept whole.
}

}  // namespace spindle
