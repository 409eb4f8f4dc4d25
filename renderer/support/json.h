#pragma once
// Minimal JSON writing for the command line's machine-readable output.
#include <string>
#include <string_view>

#include <glm/glm.hpp>

namespace spindle::json {

/// Shortest text that reads back as the same double (std::to_chars); non-finite → null.
std::string number(double v);
/// The same for a float: the shortest text that reads back as the same float.
std::string number(float v);
/// A quoted, escaped JSON string.
std::string string(std::string_view s);
std::string array(const double* v, int n);
inline std::string vec3(const glm::dvec3& v) { return array(&v.x, 3); }

}  // namespace spindle::json
