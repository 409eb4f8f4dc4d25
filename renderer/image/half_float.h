#pragma once
// Floats to half floats exactly as Imath rounds them (imath_float_to_half: to nearest,
// ties to even), eight at a time with the CPU's F16C conversion where it has one. The
// two agree on every float but NaN payloads (checked over all 2^32 floats); a block
// holding a NaN is converted by Imath, so the bits never depend on the machine.
#include <cstddef>
#include <cstdint>

namespace spindle {

/// out[i] = imath_float_to_half(in[i]) for i < n.
void floatsToHalves(const float* in, size_t n, std::uint16_t* out);

/// Whether floatsToHalves uses F16C on this CPU (for tests and benchmarks).
bool halvesUseF16c();

}  // namespace spindle
