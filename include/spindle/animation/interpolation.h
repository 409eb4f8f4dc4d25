#pragma once
/// Interpolation of unit quaternions (SLERP, NLERP, SQUAD) and of vectors
/// (linear, Catmull-Rom), as docs/conventions.md defines them.
#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

namespace spindle {

/// 4D dot product of the whole quaternions: cos θ of the arc between them on S^3.
double quatDot(const glm::dquat& a, const glm::dquat& b);

/// SLERP on the short arc: qf is flipped to -qf when qs·qf < 0. Constant angular speed;
/// near θ = 0 it switches to normalised linear interpolation (no division by ~0).
glm::dquat slerp(const glm::dquat& qs, const glm::dquat& qf, double t);

/// SLERP along the arc through qf as given (no flip): the long way when qs·qf < 0.
glm::dquat slerpLongArc(const glm::dquat& qs, const glm::dquat& qf, double t);

/// The power form qs (qs^-1 qf)^t, on the arc as given; equal to slerpLongArc.
glm::dquat slerpPowerForm(const glm::dquat& qs, const glm::dquat& qf, double t);

/// Normalised linear interpolation on the short arc (not constant speed).
glm::dquat nlerp(const glm::dquat& qs, const glm::dquat& qf, double t);

/// Quaternion logarithm and exponential of unit / pure quaternions.
glm::dquat quatLog(const glm::dquat& q);
glm::dquat quatExp(const glm::dquat& q);

/// SQUAD's inner control point for key q with neighbours prev and next (all on one hemisphere).
glm::dquat squadControl(const glm::dquat& prev, const glm::dquat& q, const glm::dquat& next);

/// SQUAD between q1 and q2 with their control points s1, s2.
glm::dquat squad(const glm::dquat& q1, const glm::dquat& q2, const glm::dquat& s1,
                 const glm::dquat& s2, double t);

/// Cubic Hermite segment from p1 (at t=0) to p2 (t=1) with tangents m1, m2 (per unit t).
glm::dvec3 hermite(const glm::dvec3& p1, const glm::dvec3& p2, const glm::dvec3& m1,
                   const glm::dvec3& m2, double t);

}  // namespace spindle
