#pragma once
// Arithmetic for lane loops: the loops over the 16 lanes of a packet that the kernels are
// made of. Each is straight-line code with selects, so that the compiler vectorises it;
// what a lane loop calls is always inlined (no out-of-line copy is emitted, so no wide
// build's copy can be shared with the baseline code: tests/kernel_symbols.sh). The
// kernels call no glm function but plain accessors, for the same reason.
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

#include "trace/ray_packet.h"

#ifndef SPINDLE_KERNEL_NS
#define SPINDLE_KERNEL_NS kernel_baseline
#endif

namespace spindle::SPINDLE_KERNEL_NS {

constexpr int N = kPacketSize;
constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kInvPi = 0.318309886183790671f;

inline bool finite3(float x, float y, float z) { return std::isfinite(x) && std::isfinite(y) && std::isfinite(z); }

/// c ? a : b by bit masks: GCC turns some float selects (two on one condition) into
/// branches, which keep a lane loop from vectorising; this form stays a select.
SPINDLE_PACKET_INLINE float selectF(bool c, float a, float b) {
  const std::uint32_t m = 0u - static_cast<std::uint32_t>(c);
  return std::bit_cast<float>((std::bit_cast<std::uint32_t>(a) & m) | (std::bit_cast<std::uint32_t>(b) & ~m));
}

}  // namespace spindle::SPINDLE_KERNEL_NS
