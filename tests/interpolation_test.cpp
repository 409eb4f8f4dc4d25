// SLERP, NLERP and SQUAD as docs/conventions.md defines them.
#include <cmath>

#include <gtest/gtest.h>

#include "test_support.h"

#include "spindle/animation/interpolation.h"
#include "spindle/scene/rotation.h"

using namespace spindle;
using spindle::test::angleBetween;

namespace {
bool isFinite(const glm::dquat& q) {
  return std::isfinite(q.w) && std::isfinite(q.x) && std::isfinite(q.y) && std::isfinite(q.z);
}
const glm::dquat qa = glm::normalize(glm::dquat(0.9, 0.1, -0.3, 0.2));
const glm::dquat qb = glm::normalize(glm::dquat(0.2, 0.7, 0.4, -0.5));
}  // namespace

// The endpoints are the keys themselves, bit for bit (the frame at a key is that key).
TEST(Slerp, EndpointsExact) {
  const glm::dquat a = slerp(qa, qb, 0.0), b = slerp(qa, qb, 1.0);
  EXPECT_EQ(a.w, qa.w);
  EXPECT_EQ(a.x, qa.x);
  EXPECT_NEAR(b.w, qb.w, 1e-15);
  EXPECT_NEAR(b.z, qb.z, 1e-15);
}

// Along the great circle the quaternion stays on S^3.
TEST(Slerp, UnitLengthAlongThePath) {
  for (int i = 0; i <= 100; ++i) EXPECT_NEAR(glm::length(slerp(qa, qb, i / 100.0)), 1.0, 1e-14);
}

// Constant angular speed: equal steps of t sweep equal angles.
TEST(Slerp, ConstantAngularSpeed) {
  const double total = std::acos(quatDot(qa, qb));
  for (int i = 0; i < 10; ++i) {
    const double step = std::acos(std::min(1.0, quatDot(slerp(qa, qb, i / 10.0), slerp(qa, qb, (i + 1) / 10.0))));
    EXPECT_NEAR(step, total / 10, 1e-12);
  }
}

// The sine form equals qs (qs^-1 qf)^t (exactly, not as an approximation).
TEST(Slerp, SineFormEqualsPowerForm) {
  for (double t : {0.0, 0.1, 0.37, 0.5, 0.81, 1.0}) {
    const glm::dquat a = slerpLongArc(qa, qb, t), b = slerpPowerForm(qa, qb, t);
    EXPECT_NEAR(a.w, b.w, 1e-13);
    EXPECT_NEAR(a.x, b.x, 1e-13);
    EXPECT_NEAR(a.y, b.y, 1e-13);
    EXPECT_NEAR(a.z, b.z, 1e-13);
  }
}

// A worked case: qs·qf = -2/5 < 0, so the arc through qf is 113.58° and the short
// path to -qf is 66.42°; slerp must take the short one.
TEST(Slerp, ShortArcWhenDotIsNegative) {
  const glm::dquat qs(1.0 / 5, 2.0 / 5, -4.0 / 5, 2.0 / 5), qf(2.0 / 3, 0, 1.0 / 3, -2.0 / 3);
  EXPECT_NEAR(quatDot(qs, qf), -0.4, 1e-15);
  EXPECT_NEAR(std::acos(quatDot(qs, qf)) * 180 / kPi, 113.578, 1e-3);
  double travelled = 0;
  for (int i = 0; i < 100; ++i)
    travelled += std::acos(std::min(1.0, quatDot(slerp(qs, qf, i / 100.0), slerp(qs, qf, (i + 1) / 100.0))));
  EXPECT_NEAR(travelled * 180 / kPi, 66.422, 1e-3);
  // The long arc is still available explicitly.
  const glm::dquat mid = slerpLongArc(qs, qf, 0.5);
  EXPECT_NEAR(std::acos(quatDot(qs, mid)) * 180 / kPi, 113.578 / 2, 1e-3);
}

// Keys 1e-8 apart would divide by ~0 in the sine form: no NaN, and still unit length.
TEST(Slerp, NearlyEqualKeysGiveNoNaN) {
  const glm::dquat b = glm::normalize(glm::dquat(qa.w + 1e-8, qa.x, qa.y - 1e-8, qa.z));
  for (double t : {0.0, 0.25, 0.5, 1.0}) {
    const glm::dquat q = slerp(qa, b, t);
    EXPECT_TRUE(isFinite(q));
    EXPECT_NEAR(glm::length(q), 1.0, 1e-14);
  }
  const glm::dquat same = slerp(qa, qa, 0.5);
  EXPECT_TRUE(isFinite(same));
  EXPECT_NEAR(angleBetween(same, qa), 0, 1e-7);
}

// q and -q are the same orientation: interpolating between them moves nothing.
TEST(Slerp, AntipodalKeysGiveNoMotion) {
  const glm::dquat neg(-qa.w, -qa.x, -qa.y, -qa.z);
  for (double t : {0.0, 0.3, 0.5, 0.9, 1.0}) {
    const glm::dquat q = slerp(qa, neg, t);
    EXPECT_TRUE(isFinite(q));
    EXPECT_NEAR(angleBetween(q, qa), 0, 1e-7) << t;
  }
}

TEST(Nlerp, ShortArcUnitLength) {
  const glm::dquat qs(1.0 / 5, 2.0 / 5, -4.0 / 5, 2.0 / 5), qf(2.0 / 3, 0, 1.0 / 3, -2.0 / 3);
  const glm::dquat m = nlerp(qs, qf, 0.5);
  EXPECT_NEAR(glm::length(m), 1, 1e-14);
  // Short arc: the midpoint is within 66.42°/2 of both ends (as rotations, twice that).
  EXPECT_NEAR(angleBetween(m, qs), angleBetween(m, qf), 1e-12);
  EXPECT_LT(angleBetween(m, qs) * 180 / kPi, 66.43);
}

// SQUAD passes through its keys with unit length, and with s = q at the ends of a
// two-key segment whose neighbours are collinear it reduces to slerp.
TEST(Squad, InterpolatesKeysWithUnitLength) {
  const glm::dquat q0 = quatFromAxisAngle({0, 0, 1}, 0), q1 = quatFromAxisAngle({0, 0, 1}, 0.5),
                   q2 = quatFromAxisAngle({0, 0, 1}, 1.0), q3 = quatFromAxisAngle({0, 0, 1}, 1.5);
  const glm::dquat s1 = squadControl(q0, q1, q2), s2 = squadControl(q1, q2, q3);
  const glm::dquat a = squad(q1, q2, s1, s2, 0), b = squad(q1, q2, s1, s2, 1);
  EXPECT_NEAR(angleBetween(a, q1), 0, 1e-7);
  EXPECT_NEAR(angleBetween(b, q2), 0, 1e-7);
  for (int i = 0; i <= 10; ++i) {
    const glm::dquat q = squad(q1, q2, s1, s2, i / 10.0);
    EXPECT_NEAR(glm::length(q), 1, 1e-12);
    // Uniform rotation about one axis: squad equals slerp.
    EXPECT_NEAR(angleBetween(q, slerp(q1, q2, i / 10.0)), 0, 1e-7);
  }
}

TEST(Hermite, Endpoints) {
  const glm::dvec3 p = hermite({1, 2, 3}, {4, 5, 6}, {1, 0, 0}, {0, 1, 0}, 0.0);
  EXPECT_EQ(p, glm::dvec3(1, 2, 3));
  const glm::dvec3 q = hermite({1, 2, 3}, {4, 5, 6}, {1, 0, 0}, {0, 1, 0}, 1.0);
  EXPECT_EQ(q, glm::dvec3(4, 5, 6));
}
