#pragma once
/// The ways a user can write an orientation, each turned into one unit quaternion
/// (docs/conventions.md). glm::dquat is stored x,y,z,w but constructed glm::dquat(w, x, y, z).
#include <array>
#include <string_view>
#include <optional>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

namespace spindle {

/// Euler orders: the letters name the fixed axes in the order the rotations are applied.
/// `xyz` rotates about x by a, then y by b, then z by c: R = Rz(c) Ry(b) Rx(a).
enum class EulerOrder { XYZ, XZY, YXZ, YZX, ZXY, ZYX };

std::optional<EulerOrder> parseEulerOrder(std::string_view text);
std::string_view eulerOrderName(EulerOrder order);

/// |v| without overflow or underflow: glm::length where its squares are in range (the
/// same bits), else scaled by the largest component first ([1e200, 1e200, 0] is 1.41e200,
/// not inf).
double safeLength(const glm::dvec3& v);
double safeLength(const glm::dvec4& v);
/// v / |v| (v nonzero and finite): glm::normalize's bits where its squares are in range,
/// and [1e200, 1e200, 0] gives (1, 1, 0)/√2, where glm::normalize gives 0.
glm::dvec3 unitVector(const glm::dvec3& v);
/// The unit quaternion along (w, x, y, z), nonzero and finite, the same way.
glm::dquat unitQuaternion(double w, double x, double y, double z);

/// Rotation by `radians` counter-clockwise (right-hand rule) about `axis` (any length > 0):
/// q = (cos θ/2, sin θ/2 · n).
glm::dquat quatFromAxisAngle(const glm::dvec3& axis, double radians);

/// Fixed-axis Euler angles in radians, applied in `order`.
glm::dquat quatFromEuler(const glm::dvec3& radians, EulerOrder order);

/// The rotation made by reflecting in the plane with normal n1, then in the plane with
/// normal n2: q = n2 n1 (n as pure unit quaternions). Normals need not be unit.
glm::dquat quatFromReflections(const glm::dvec3& n1, const glm::dvec3& n2);

/// Reflection in the plane through 0 with normal n: S_n(p) = -n p n^-1.
glm::dvec3 reflectInPlane(const glm::dvec3& n, const glm::dvec3& p);

/// R_q(p) = q p q̄ for a unit quaternion q.
glm::dvec3 rotatePoint(const glm::dquat& q, const glm::dvec3& p);

/// The 3x3 matrix of R_q (columns are the images of e1, e2, e3).
glm::dmat3 rotationMatrix(const glm::dquat& q);

}  // namespace spindle
