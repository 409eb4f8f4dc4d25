#include "spindle/animation/interpolation.h"

#include <algorithm>
#include <cmath>

namespace spindle {

namespace {
// Below this angle between keys the sine form loses precision: use NLERP instead.
constexpr double kSmallAngle = 1e-6;

glm::dquat scaled(const glm::dquat& q, double s) { return glm::dquat(q.w * s, q.x * s, q.y * s, q.z * s); }
glm::dquat added(const glm::dquat& a, const glm::dquat& b) {
  return glm::dquat(a.w + b.w, a.x + b.x, a.y + b.y, a.z + b.z);
}
}  // namespace

double quatDot(const glm::dquat& a, const glm::dquat& b) {
  return a.w * b.w + a.x * b.x + a.y * b.y + a.z * b.z;
}

glm::dquat slerpLongArc(const glm::dquat& qs, const glm::dquat& qf, double t) {
  const double c = std::clamp(quatDot(qs, qf), -1.0, 1.0);
  const double theta = std::acos(c);
  const double s = std::sin(theta);
  if (s < kSmallAngle) {
    // θ ≈ 0: the sine form divides by ~0. θ ≈ π only arises on the long arc of
    // antipodal keys (the same rotation): hold the start.
    if (c < 0) return qs;
    return glm::normalize(added(scaled(qs, 1 - t), scaled(qf, t)));
  }
  return added(scaled(qs, std::sin((1 - t) * theta) / s), scaled(qf, std::sin(t * theta) / s));
}

glm::dquat slerp(const glm::dquat& qs, const glm::dquat& qf, double t) {
  return slerpLongArc(qs, quatDot(qs, qf) < 0 ? scaled(qf, -1) : qf, t);
}

glm::dquat nlerp(const glm::dquat& qs, const glm::dquat& qf, double t) {
  const glm::dquat f = quatDot(qs, qf) < 0 ? scaled(qf, -1) : qf;
  return glm::normalize(added(scaled(qs, 1 - t), scaled(f, t)));
}

glm::dquat quatLog(const glm::dquat& q) {
  const glm::dvec3 v(q.x, q.y, q.z);
  const double vlen = glm::length(v);
  const double angle = std::atan2(vlen, q.w);
  if (vlen < 1e-300) return glm::dquat(std::log(glm::length(q)), 0, 0, 0);
  const glm::dvec3 u = v * (angle / vlen);
  return glm::dquat(std::log(glm::length(q)), u.x, u.y, u.z);
}

glm::dquat quatExp(const glm::dquat& q) {
  const glm::dvec3 v(q.x, q.y, q.z);
  const double a = glm::length(v);
  const double ew = std::exp(q.w);
  if (a < 1e-300) return glm::dquat(ew, 0, 0, 0);
  const glm::dvec3 u = v * (ew * std::sin(a) / a);
  return glm::dquat(ew * std::cos(a), u.x, u.y, u.z);
}

glm::dquat slerpPowerForm(const glm::dquat& qs, const glm::dquat& qf, double t) {
  // (qs^-1 qf)^t = exp(t log(qs^-1 qf)); qs^-1 = q̄s for unit quaternions.
  const glm::dquat rel = glm::conjugate(qs) * qf;
  return qs * quatExp(scaled(quatLog(rel), t));
}

glm::dquat squadControl(const glm::dquat& prev, const glm::dquat& q, const glm::dquat& next) {
  const glm::dquat inv = glm::conjugate(q);
  const glm::dquat sum = added(quatLog(inv * next), quatLog(inv * prev));
  return glm::normalize(q * quatExp(scaled(sum, -0.25)));
}

glm::dquat squad(const glm::dquat& q1, const glm::dquat& q2, const glm::dquat& s1,
                 const glm::dquat& s2, double t) {
  return glm::normalize(slerpLongArc(slerpLongArc(q1, q2, t), slerpLongArc(s1, s2, t), 2 * t * (1 - t)));
}

glm::dvec3 hermite(const glm::dvec3& p1, const glm::dvec3& p2, const glm::dvec3& m1,
                   const glm::dvec3& m2, double t) {
  const double t2 = t * t, t3 = t2 * t;
  return (2 * t3 - 3 * t2 + 1) * p1 + (t3 - 2 * t2 + t) * m1 + (-2 * t3 + 3 * t2) * p2 + (t3 - t2) * m2;
}

}  // namespace spindle
