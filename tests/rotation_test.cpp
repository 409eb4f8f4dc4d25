// The worked values of docs/conventions.md: exact results of quaternion algebra the renderer relies on.
#include <cmath>

#include <gtest/gtest.h>

#include "spindle/support/constants.h"

#include "spindle/scene/rotation.h"

using namespace spindle;

namespace {
constexpr double kTol = 1e-6;  // the worked values have six decimals

void expectVec(const glm::dvec3& v, double x, double y, double z, double tol = 1e-12) {
  EXPECT_NEAR(v.x, x, tol);
  EXPECT_NEAR(v.y, y, tol);
  EXPECT_NEAR(v.z, z, tol);
}
void expectQuat(const glm::dquat& q, double w, double x, double y, double z, double tol = 1e-12) {
  EXPECT_NEAR(q.w, w, tol);
  EXPECT_NEAR(q.x, x, tol);
  EXPECT_NEAR(q.y, y, tol);
  EXPECT_NEAR(q.z, z, tol);
}
}  // namespace

// Example i: axis (4,2,4), angle π/3 gives q = (√3/2, 1/3, 1/6, 1/3).
TEST(Rotation, ExampleIQuaternion) {
  const glm::dquat q = quatFromAxisAngle({4, 2, 4}, kPi / 3);
  expectQuat(q, std::sqrt(3.0) / 2, 1.0 / 3, 1.0 / 6, 1.0 / 3);
}

// The columns of R_q are the images of e1, e2, e3 (six decimals), and the axis
// (2,1,2) is fixed.
TEST(Rotation, ExampleIMatrixColumns) {
  const glm::dquat q = quatFromAxisAngle({4, 2, 4}, kPi / 3);
  const glm::dmat3 m = rotationMatrix(q);
  expectVec(m[0], 0.722222, 0.688461, -0.066453, kTol);
  expectVec(m[1], -0.466239, 0.555556, 0.688461, kTol);
  expectVec(m[2], 0.510897, -0.466239, 0.722222, kTol);
  expectVec(rotatePoint(q, {2, 1, 2}), 2, 1, 2);
  // And agrees with GLM's own matrix of the same quaternion.
  const glm::dmat3 g = glm::mat3_cast(q);
  for (int c = 0; c < 3; ++c) expectVec(m[c], g[c].x, g[c].y, g[c].z);
}

// Example ii: q2 q1 = (-6, -2, 13, 4)/15 (apply q1 first); the other order gives
// (-6, 10, 5, 8)/15: quaternion products do not commute.
TEST(Rotation, ExampleIIComposition) {
  const glm::dquat q1(1.0 / 5, 2.0 / 5, 4.0 / 5, 2.0 / 5);
  const glm::dquat q2(2.0 / 3, 0, 1.0 / 3, 2.0 / 3);
  expectQuat(q2 * q1, -6.0 / 15, -2.0 / 15, 13.0 / 15, 4.0 / 15);
  expectQuat(q1 * q2, -6.0 / 15, 10.0 / 15, 5.0 / 15, 8.0 / 15);
  // cos α/2 = -2/5, sin α/2 = √21/5, axis (-2, 13, 4)/(3√21).
  const glm::dquat q = q2 * q1;
  const double s = glm::length(glm::dvec3(q.x, q.y, q.z));
  EXPECT_NEAR(s, std::sqrt(21.0) / 5, 1e-12);
  expectVec(glm::dvec3(q.x, q.y, q.z) / s, -2 / (3 * std::sqrt(21.0)), 13 / (3 * std::sqrt(21.0)),
            4 / (3 * std::sqrt(21.0)));
  // R_q2 R_q1 = R_(q2 q1) on any point.
  const glm::dvec3 p(0.3, -1.2, 2.5);
  const glm::dvec3 a = rotatePoint(q2, rotatePoint(q1, p));
  const glm::dvec3 b = rotatePoint(q2 * q1, p);
  expectVec(a, b.x, b.y, b.z);
}

// S_j(x) = j x j = (x1, -x2, x3); points in the plane are fixed, the normal is negated.
TEST(Rotation, ReflectionInPlane) {
  expectVec(reflectInPlane({0, 1, 0}, {1, 2, 3}), 1, -2, 3);
  const glm::dvec3 n = glm::normalize(glm::dvec3(1, 2, 2));
  const glm::dvec3 u = glm::normalize(glm::cross(n, glm::dvec3(0, 0, 1)));
  const glm::dvec3 r = reflectInPlane(n, u + 0.7 * n);
  expectVec(r, (u - 0.7 * n).x, (u - 0.7 * n).y, (u - 0.7 * n).z);
}

// Two reflections make a rotation by twice the angle between the planes about their
// line of intersection: planes x=0 and the one at 30° from it about z give 60° about z.
TEST(Rotation, TwoReflectionsAreARotation) {
  const double a = kPi / 6;
  const glm::dvec3 n1(1, 0, 0), n2(std::cos(a), std::sin(a), 0);
  const glm::dquat q = quatFromReflections(n1, n2);
  // q = n2 n1 = (-cos 30°, 0, 0, -sin 30°): the same rotation as +(cos 30°, 0, 0, sin 30°).
  const glm::dquat expected = quatFromAxisAngle({0, 0, 1}, 2 * a);
  expectQuat(q, -expected.w, -expected.x, -expected.y, -expected.z);
  const glm::dvec3 p(0.4, -0.9, 1.7);
  const glm::dvec3 twice = reflectInPlane(n2, reflectInPlane(n1, p));
  const glm::dvec3 rotated = rotatePoint(q, p);
  expectVec(twice, rotated.x, rotated.y, rotated.z);
}

// R_j is the rotation of 180° about x2 (not 90°).
TEST(Rotation, JIsAHalfTurn) {
  const glm::dquat j(0, 0, 1, 0);
  expectVec(rotatePoint(j, {1, 0, 0}), -1, 0, 0);
  expectVec(rotatePoint(j, {0, 0, 1}), 0, 0, -1);
  expectVec(rotatePoint(j, {0, 1, 0}), 0, 1, 0);
}

namespace {
glm::dmat3 axisMatrix(char axis, double a) {
  const double c = std::cos(a), s = std::sin(a);
  // Column-major: glm::dmat3(col0, col1, col2).
  if (axis == 'x') return glm::dmat3(glm::dvec3(1, 0, 0), glm::dvec3(0, c, s), glm::dvec3(0, -s, c));
  if (axis == 'y') return glm::dmat3(glm::dvec3(c, 0, -s), glm::dvec3(0, 1, 0), glm::dvec3(s, 0, c));
  return glm::dmat3(glm::dvec3(c, s, 0), glm::dvec3(-s, c, 0), glm::dvec3(0, 0, 1));
}
}  // namespace

// Each order: the first letter's rotation is applied first, so for `xyz`
// R = Rz(c) Ry(b) Rx(a) for order xyz (docs/conventions.md).
TEST(Rotation, EulerOrdersMatchMatrixProducts) {
  const glm::dvec3 angles(0.3, -0.7, 1.1);
  for (const char* name : {"xyz", "xzy", "yxz", "yzx", "zxy", "zyx"}) {
    const auto order = parseEulerOrder(name);
    ASSERT_TRUE(order);
    const glm::dmat3 expected = axisMatrix(name[2], angles[2]) * axisMatrix(name[1], angles[1]) * axisMatrix(name[0], angles[0]);
    const glm::dmat3 got = rotationMatrix(quatFromEuler(angles, *order));
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < 3; ++r) EXPECT_NEAR(got[c][r], expected[c][r], 1e-12) << name;
  }
  EXPECT_FALSE(parseEulerOrder("xxy"));
}

// Gimbal lock: at b = 90° (order xyz) the first and last rotations act about the same
// line, so (a, 90°, c) and (a + d, 90°, c + d) are the same rotation.
TEST(Rotation, GimbalLockLosesOneDegreeOfFreedom) {
  const double b = kPi / 2;
  const glm::dquat q1 = quatFromEuler({0.2, b, 0.5}, EulerOrder::XYZ);
  const glm::dquat q2 = quatFromEuler({0.6, b, 0.9}, EulerOrder::XYZ);
  const glm::dmat3 m1 = rotationMatrix(q1), m2 = rotationMatrix(q2);
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) EXPECT_NEAR(m1[c][r], m2[c][r], 1e-12);
  // Away from the lock the same change of angles is a different rotation.
  const glm::dmat3 m3 = rotationMatrix(quatFromEuler({0.2, 0.3, 0.5}, EulerOrder::XYZ));
  const glm::dmat3 m4 = rotationMatrix(quatFromEuler({0.6, 0.3, 0.9}, EulerOrder::XYZ));
  EXPECT_GT(std::abs(m3[0][0] - m4[0][0]) + std::abs(m3[1][2] - m4[1][2]), 1e-3);
}

// unitVector and unitQuaternion: glm's bits for ordinary values (no scene changes by a
// last bit), and the direction where glm's squares overflow or underflow.
TEST(Rotation, UnitVectorsKeepGlmsBitsAndSurviveHugeValues) {
  const glm::dvec3 v(0.3, -1.7, 2.9);
  EXPECT_EQ(unitVector(v), glm::normalize(v));
  const glm::dvec4 q(0.9, 0.1, -0.3, 0.2);
  const glm::dquat u = unitQuaternion(q[0], q[1], q[2], q[3]);
  const double len = glm::length(q);
  EXPECT_EQ(u.w, q[0] / len);
  EXPECT_EQ(u.x, q[1] / len);
  EXPECT_EQ(u.z, q[3] / len);
  EXPECT_NEAR(unitVector(glm::dvec3(1e200, 1e200, 0)).x, std::sqrt(0.5), 1e-15);
  EXPECT_NEAR(unitVector(glm::dvec3(0, 3e-200, 4e-200)).z, 0.8, 1e-15);
  EXPECT_NEAR(safeLength(glm::dvec3(3e200, 4e200, 0)), 5e200, 1e186);
  EXPECT_NEAR(unitQuaternion(1e-300, 0, 0, 1e-300).w, std::sqrt(0.5), 1e-15);
}
