#pragma once
/// The mathematical constants, defined once (the kernels' float forms: trace/lane_math.h).
namespace spindle {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kRadiansPerDegree = kPi / 180;

}  // namespace spindle
