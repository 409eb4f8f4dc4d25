#pragma once
// Pieces of test scenes and of comparing their frames, shared by the render tests.
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace spindle::test {

/// Two float buffers hold the same bits (NaNs included).
template <class A, class B>
bool sameBits(const std::vector<float, A>& a, const std::vector<float, B>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
}

/// A unit sphere's profile: a semicircle from pole to pole in `points` steps, as YAML.
inline std::string sphereShape(int points) {
  const double pi = 3.14159265358979323846;
  std::string p = "[";
  for (int i = 0; i <= points; ++i) {
    const double a = -pi / 2 + pi * i / points;
    char buf[64];
    std::snprintf(buf, sizeof buf, "%s[%.17g, %.17g]", i ? ", " : "", (i == 0 || i == points) ? 0.0 : std::cos(a), std::sin(a));
    p += buf;
  }
  return p + "]";
}

}  // namespace spindle::test
