#include "spindle/animation.h"

#include <algorithm>
#include <cmath>

#include <glm/gtc/matrix_transform.hpp>

#include "spindle/interpolation.h"

namespace spindle {

namespace {

/// The key segment holding `time`: index i with keys[i].time <= time < keys[i+1].time and
/// the fraction u in [0, 1). Callers handle the clamped ends first.
template <class Key>
std::pair<size_t, double> segmentAt(const std::vector<Key>& keys, double time) {
  auto it = std::upper_bound(keys.begin(), keys.end(), time,
                             [](double t, const Key& k) { return t < k.time; });
  const size_t i = static_cast<size_t>(it - keys.begin()) - 1;
  const double u = (time - keys[i].time) / (keys[i + 1].time - keys[i].time);
  return {i, u};
}

glm::dquat negated(const glm::dquat& q) { return glm::dquat(-q.w, -q.x, -q.y, -q.z); }

/// Keys flipped onto one hemisphere in sequence, so that SQUAD takes the short arcs.
glm::dquat alignedKey(const std::vector<RotationKey>& keys, size_t index) {
  glm::dquat a = keys[0].q;
  for (size_t i = 1; i <= index; ++i) a = quatDot(a, keys[i].q) < 0 ? negated(keys[i].q) : keys[i].q;
  return a;
}

}  // namespace

glm::dquat evaluateRotation(const RotationTrack& track, double time) {
  const auto& keys = track.keys;
  if (keys.empty()) return glm::dquat(1, 0, 0, 0);
  if (time <= keys.front().time) return keys.front().q;
  if (time >= keys.back().time) return keys.back().q;
  const auto [i, u] = segmentAt(keys, time);
  const RotationKey& a = keys[i];
  const RotationKey& b = keys[i + 1];
  switch (track.interpolation) {
    case RotationInterpolation::Step: return a.q;
    case RotationInterpolation::Nlerp: return nlerp(a.q, b.q, u);
    case RotationInterpolation::Slerp: return slerp(a.q, b.q, u);
    case RotationInterpolation::Euler: {
      // The loader guarantees euler angles of one order on every key of such a track.
      const glm::dvec3 angles = glm::mix(*a.eulerRadians, *b.eulerRadians, u);
      return quatFromEuler(angles, a.order);
    }
    case RotationInterpolation::Squad: {
      const size_t n = keys.size();
      const glm::dquat q0 = alignedKey(keys, i);
      const glm::dquat q1 = quatDot(q0, b.q) < 0 ? negated(b.q) : b.q;
      const glm::dquat prev = i > 0 ? (quatDot(q0, keys[i - 1].q) < 0 ? negated(keys[i - 1].q) : keys[i - 1].q) : q0;
      const glm::dquat next = i + 2 < n ? (quatDot(q1, keys[i + 2].q) < 0 ? negated(keys[i + 2].q) : keys[i + 2].q) : q1;
      const glm::dquat s0 = squadControl(prev, q0, q1);
      const glm::dquat s1 = squadControl(q0, q1, next);
      return squad(q0, q1, s0, s1, u);
    }
  }
  return a.q;
}

glm::dvec3 evaluateVector(const VectorTrack& track, double time) {
  const auto& keys = track.keys;
  if (keys.empty()) return track.fallback;
  if (time <= keys.front().time) return keys.front().value;
  if (time >= keys.back().time) return keys.back().value;
  const auto [i, u] = segmentAt(keys, time);
  const VectorKey& a = keys[i];
  const VectorKey& b = keys[i + 1];
  switch (track.interpolation) {
    case VectorInterpolation::Step: return a.value;
    case VectorInterpolation::Linear: return a.value + (b.value - a.value) * u;
    case VectorInterpolation::CatmullRom: {
      // Tangents by central differences in time (one-sided at the ends): C1 in time
      // even for unevenly spaced keys.
      auto tangent = [&](size_t k) {
        const size_t lo = k > 0 ? k - 1 : k;
        const size_t hi = k + 1 < keys.size() ? k + 1 : k;
        return (keys[hi].value - keys[lo].value) / (keys[hi].time - keys[lo].time);
      };
      const double dt = b.time - a.time;
      return hermite(a.value, b.value, tangent(i) * dt, tangent(i + 1) * dt, u);
    }
  }
  return a.value;
}

namespace {

constexpr double kDegenerate = 1e-9;

glm::dvec3 anyPerpendicular(const glm::dvec3& f) {
  const glm::dvec3 helper = std::abs(f.y) < 0.9 ? glm::dvec3(0, 1, 0) : glm::dvec3(1, 0, 0);
  return glm::normalize(glm::cross(f, helper));
}

glm::dvec3 forwardAt(const CameraDesc& camera, double time, const glm::dvec3& position) {
  const glm::dvec3 d = evaluateVector(camera.lookAt, time) - position;
  const double len = glm::length(d);
  return len > 1e-12 ? d / len : glm::dvec3(0, 1, 0);
}

/// The right vector for `forward`, continuous with `previous`: the sign follows the
/// previous right, and at the pole (forward ∥ up) the previous right is carried over.
glm::dvec3 continuousRight(const glm::dvec3& forward, const glm::dvec3& up, const glm::dvec3& previous) {
  const glm::dvec3 r = glm::cross(forward, up);
  const double len = glm::length(r);
  if (len < kDegenerate) {
    const glm::dvec3 p = previous - glm::dot(previous, forward) * forward;
    return glm::length(p) > kDegenerate ? glm::normalize(p) : anyPerpendicular(forward);
  }
  const glm::dvec3 n = r / len;
  return glm::dot(n, previous) < 0 ? -n : n;
}

}  // namespace

CameraState evaluateCamera(const CameraDesc& camera, double time, double fps) {
  CameraState state;
  state.fovDegrees = camera.fovDegrees;
  state.position = evaluateVector(camera.position, time);
  if (camera.useOrientation) {
    const glm::dquat q = evaluateRotation(camera.orientation, time);
    state.forward = rotatePoint(q, {0, 1, 0});
    state.up = rotatePoint(q, {0, 0, 1});
    state.right = glm::cross(state.forward, state.up);
    return state;
  }
  const glm::dvec3 up = glm::normalize(camera.up);
  state.forward = forwardAt(camera, time, state.position);

  // Roll continuity: a look-at camera passing over the pole would flip its roll by 180°
  // in one frame. Walk the path from the first key at a fixed rate so that the right
  // vector never jumps; the walk is recomputed from scratch for every frame.
  const auto& pk = camera.position.keys;
  const auto& lk = camera.lookAt.keys;
  double t0 = time;
  if (pk.size() > 1) t0 = std::min(t0, pk.front().time);
  if (lk.size() > 1) t0 = std::min(t0, lk.front().time);
  glm::dvec3 right;
  {
    const glm::dvec3 p0 = evaluateVector(camera.position, t0);
    const glm::dvec3 f0 = forwardAt(camera, t0, p0);
    const glm::dvec3 r0 = glm::cross(f0, up);
    right = glm::length(r0) > kDegenerate ? glm::normalize(r0) : anyPerpendicular(f0);
  }
  if (time > t0) {
    const double h = 1.0 / (4.0 * fps);
    const int steps = static_cast<int>(std::min(200000.0, std::ceil((time - t0) / h)));
    for (int k = 1; k <= steps; ++k) {
      const double tk = k == steps ? time : t0 + (time - t0) * k / steps;
      const glm::dvec3 pk_ = evaluateVector(camera.position, tk);
      right = continuousRight(forwardAt(camera, tk, pk_), up, right);
    }
  }
  state.right = continuousRight(state.forward, up, right);
  state.up = glm::normalize(glm::cross(state.right, state.forward));
  return state;
}

FrameState evaluate(const SceneDesc& scene, double frame) {
  FrameState state;
  state.frame = frame;
  state.time = scene.timeOfFrame(frame);
  state.camera = evaluateCamera(scene.camera, state.time, scene.fps);
  state.objects.reserve(scene.objects.size());
  for (const ObjectDesc& object : scene.objects) {
    ObjectState o;
    o.rotation = evaluateRotation(object.rotation, state.time);
    o.translation = evaluateVector(object.translation, state.time);
    o.scale = evaluateVector(object.scale, state.time);
    // T · R · S about the pivot: move the pivot to the origin, scale, rotate, move it back.
    o.worldFromObject = glm::translate(glm::dmat4(1), o.translation + object.pivot) * glm::mat4_cast(o.rotation) *
                        glm::scale(glm::dmat4(1), o.scale) * glm::translate(glm::dmat4(1), -object.pivot);
    state.objects.push_back(o);
  }
  return state;
}

}  // namespace spindle
