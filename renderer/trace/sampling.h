#pragma once
/// Random numbers as pure functions of their coordinates: every sample's numbers come
/// from a hash of (seed, frame, pixel, sample index, dimension), so no pixel depends on
/// thread count, tile order or which other frames a process rendered.
#include <cstdint>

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

/// A uniform float in [0, 1) from 24 bits of a hash.
inline float hashToFloat(std::uint64_t h) { return static_cast<float>(h >> 40) * (1.0f / 16777216.0f); }

/// Sample `s` of `n` of Kensler's correlated multi-jittered pattern `pattern`
/// ("Correlated Multi-Jittered Sampling", Pixar 2013): stratified in 2D and in each axis.
glm::vec2 correlatedMultiJitter(std::uint32_t s, std::uint32_t n, std::uint32_t pattern);

}  // namespace spindle
