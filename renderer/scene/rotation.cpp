#include "spindle/scene/rotation.h"

#include <algorithm>
#include <cmath>

namespace spindle {

namespace {
glm::dvec3 axisVector(char letter) {
  return letter == 'x' ? glm::dvec3(1, 0, 0) : letter == 'y' ? glm::dvec3(0, 1, 0) : glm::dvec3(0, 0, 1);
}
constexpr std::string_view kOrderNames[] = {"xyz", "xzy", "yxz", "yzx", "zxy", "zyx"};
}  // namespace

std::optional<EulerOrder> parseEulerOrder(std::string_view text) {
  for (int i = 0; i < 6; ++i)
    if (text == kOrderNames[i]) return static_cast<EulerOrder>(i);
  return std::nullopt;
}

std::string_view eulerOrderName(EulerOrder order) { return kOrderNames[static_cast<int>(order)]; }

namespace {
/// Squares of components within [2^-450, 2^450] neither overflow nor lose precision.
template <class V>
bool plainLengthIsSafe(const V& v) {
  double m = 0;
  for (int i = 0; i < V::length(); ++i) m = std::max(m, std::abs(v[i]));
  return m < 0x1p450 && m > 0x1p-450;
}
template <class V>
double scaledLength(const V& v) {
  double m = 0;
  for (int i = 0; i < V::length(); ++i) m = std::max(m, std::abs(v[i]));
  return m > 0 ? m * glm::length(v / m) : 0.0;
}
}  // namespace

double safeLength(const glm::dvec3& v) { return plainLengthIsSafe(v) ? glm::length(v) : scaledLength(v); }
double safeLength(const glm::dvec4& v) { return plainLengthIsSafe(v) ? glm::length(v) : scaledLength(v); }

glm::dvec3 unitVector(const glm::dvec3& v) {
  if (plainLengthIsSafe(v)) return glm::normalize(v);
  const double m = std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)});
  return glm::normalize(v / m);
}

glm::dquat unitQuaternion(double w, double x, double y, double z) {
  const glm::dvec4 v(w, x, y, z);
  const double len = safeLength(v);  // (v / len for ordinary quaternions, as before)
  return glm::dquat(w / len, x / len, y / len, z / len);
}

glm::dquat quatFromAxisAngle(const glm::dvec3& axis, double radians) {
  const glm::dvec3 n = unitVector(axis);
  const double s = std::sin(radians / 2);
  return glm::dquat(std::cos(radians / 2), s * n.x, s * n.y, s * n.z);
}

glm::dquat quatFromEuler(const glm::dvec3& radians, EulerOrder order) {
  const std::string_view letters = eulerOrderName(order);
  // The first rotation is applied first, so it stands rightmost in the product.
  glm::dquat q(1, 0, 0, 0);
  for (int i = 0; i < 3; ++i) q = quatFromAxisAngle(axisVector(letters[i]), radians[i]) * q;
  return q;
}

glm::dquat quatFromReflections(const glm::dvec3& n1, const glm::dvec3& n2) {
  const glm::dquat a(0, unitVector(n1));
  const glm::dquat b(0, unitVector(n2));
  return glm::normalize(b * a);
}

glm::dvec3 reflectInPlane(const glm::dvec3& n, const glm::dvec3& p) {
  const glm::dquat nq(0, unitVector(n));
  // n^-1 = -n for a unit pure quaternion, so -n p n^-1 = n p n.
  const glm::dquat r = nq * glm::dquat(0, p) * nq;
  return {r.x, r.y, r.z};
}

glm::dvec3 rotatePoint(const glm::dquat& q, const glm::dvec3& p) {
  const glm::dquat r = q * glm::dquat(0, p) * glm::conjugate(q);
  return {r.x, r.y, r.z};
}

glm::dmat3 rotationMatrix(const glm::dquat& q) {
  return glm::dmat3(rotatePoint(q, {1, 0, 0}), rotatePoint(q, {0, 1, 0}), rotatePoint(q, {0, 0, 1}));
}

}  // namespace spindle
