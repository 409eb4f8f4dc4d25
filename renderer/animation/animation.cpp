#include "spindle/animation/animation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <glm/gtc/matrix_transform.hpp>

#include "spindle/animation/interpolation.h"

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
    case RotationInterpolation::AxisAngle:  // the loader guarantees one axis on every key
      return quatFromAxisAngle(*a.axis, a.angleRadians + (b.angleRadians - a.angleRadians) * u);
    case RotationInterpolation::Squad: {
      const size_t n = keys.size();
      const glm::dquat q0 = alignedKey(keys, i);
      const glm::dquat q1 = quatDot(q0, b.q) < 0 ? negated(b.q) : b.q;
      const glm::dquat prev = i > 0 ? (quatDot(q0, keys[i - 1].q) < 0 ? negated(keys[i - 1].q) : keys[i - 1].q) : q0;
      const glm::dquat next = i + 2 < n ? (quatDot(q1, keys[i + 2].q) < 0 ? negated(keys[i + 2].q) : keys[i + 2].q) : q1;
      // Clamped: a key equal to a neighbour is its own control, so equal keys hold.
      auto same = [](const glm::dquat& x, const glm::dquat& y) { return std::abs(quatDot(x, y)) >= 1 - 1e-15; };
      const bool hold0 = track.clamp && (same(q0, q1) || (i > 0 && same(q0, prev)));
      const bool hold1 = track.clamp && (same(q0, q1) || (i + 2 < n && same(q1, next)));
      const glm::dquat s0 = hold0 ? q0 : squadControl(prev, q0, q1);
      const glm::dquat s1 = hold1 ? q1 : squadControl(q0, q1, next);
      return squad(q0, q1, s0, s1, u);
    }
  }
  return a.q;
}

double writtenAngle(const RotationTrack& track, double time) {
  const auto& keys = track.keys;
  if (track.interpolation != RotationInterpolation::AxisAngle || keys.empty()) return 0;
  if (time <= keys.front().time) return keys.front().angleRadians;
  if (time >= keys.back().time) return keys.back().angleRadians;
  const auto [i, u] = segmentAt(keys, time);
  return keys[i].angleRadians + (keys[i + 1].angleRadians - keys[i].angleRadians) * u;
}

namespace {
/// A Catmull-Rom track's tangent at key k, per second: central differences in time
/// (one-sided at the ends), so that the track is C1 in time even for uneven keys.
glm::dvec3 catmullRomTangent(const std::vector<VectorKey>& keys, size_t k, bool clamp = false) {
  const size_t lo = k > 0 ? k - 1 : k;
  const size_t hi = k + 1 < keys.size() ? k + 1 : k;
  glm::dvec3 m = (keys[hi].value - keys[lo].value) / (keys[hi].time - keys[lo].time);
  if (clamp)  // flat where a neighbour is equal or the key is a turning point (the ends too: no neighbour to follow)
    for (int c = 0; c < 3; ++c) {
      const double before = keys[k].value[c] - keys[lo].value[c], after = keys[hi].value[c] - keys[k].value[c];
      if (before * after <= 0) m[c] = 0;
    }
  return m;
}
}  // namespace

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
      const double dt = b.time - a.time;
      const glm::dvec3 m1 = catmullRomTangent(keys, i, track.clamp) * dt, m2 = catmullRomTangent(keys, i + 1, track.clamp) * dt;
      glm::dvec3 v = hermite(a.value, b.value, m1, m2, u);
      if (track.clamp)  // a hold is the key's value itself, not the cubic's rounding of it
        for (int c = 0; c < 3; ++c)
          if (a.value[c] == b.value[c] && m1[c] == 0 && m2[c] == 0) v[c] = a.value[c];
      return v;
    }
  }
  return a.value;
}

std::vector<double> vectorTrackExtremes(const VectorTrack& track) {
  std::vector<double> out;
  const auto& keys = track.keys;
  if (track.interpolation != VectorInterpolation::CatmullRom) return out;
  for (size_t i = 0; i + 1 < keys.size(); ++i) {
    const double dt = keys[i + 1].time - keys[i].time;
    const glm::dvec3 p1 = keys[i].value, p2 = keys[i + 1].value;
    const glm::dvec3 m1 = catmullRomTangent(keys, i, track.clamp) * dt, m2 = catmullRomTangent(keys, i + 1, track.clamp) * dt;
    // The Hermite cubic's derivative a u² + b u + c, per component: its roots in (0, 1).
    const glm::dvec3 qa = 6.0 * p1 + 3.0 * m1 - 6.0 * p2 + 3.0 * m2, qb = -6.0 * p1 - 4.0 * m1 + 6.0 * p2 - 2.0 * m2, qc = m1;
    for (int c = 0; c < 3; ++c) {
      std::vector<double> roots;
      if (std::abs(qa[c]) < 1e-300) {
        if (qb[c] != 0) roots.push_back(-qc[c] / qb[c]);
      } else {
        const double disc = qb[c] * qb[c] - 4 * qa[c] * qc[c];
        if (disc >= 0) {
          roots.push_back((-qb[c] + std::sqrt(disc)) / (2 * qa[c]));
          roots.push_back((-qb[c] - std::sqrt(disc)) / (2 * qa[c]));
        }
      }
      for (double u : roots)
        if (u > 0 && u < 1) out.push_back(keys[i].time + u * dt);
    }
  }
  return out;
}

namespace {

constexpr double kDegenerate = 1e-9;

glm::dvec3 anyPerpendicular(const glm::dvec3& f) {
  const glm::dvec3 helper = std::abs(f.y) < 0.9 ? glm::dvec3(0, 1, 0) : glm::dvec3(1, 0, 0);
  return glm::normalize(glm::cross(f, helper));
}

/// The camera's up at `time`, normalised (the loader refuses zero keys; an interpolated
/// up that passes through zero keeps +z).
glm::dvec3 upAt(const CameraDesc& camera, double time) {
  const glm::dvec3 up = evaluateVector(camera.up, time);
  const double len = glm::length(up);
  return len > 1e-12 ? up / len : glm::dvec3(0, 0, 1);
}

/// The view direction at `time`, or nothing where position and look_at meet.
bool viewDirection(const CameraDesc& camera, double time, const glm::dvec3& position, glm::dvec3& forward) {
  const glm::dvec3 d = evaluateVector(camera.lookAt, time) - position;
  const double len = glm::length(d);
  if (!(len > 1e-12)) return false;
  forward = d / len;
  return true;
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

/// At most this many grid points (four a frame for a million frames of keys); a camera
/// whose keys span longer gets a coarser grid.
constexpr size_t kMaxRollPoints = size_t{1} << 22;

double gridTime(const CameraRoll& roll, size_t k, double t1) { return std::min(t1, roll.t0 + static_cast<double>(k) * roll.step); }

/// The camera's keys' span (t0, t1), and whether anything in it moves.
bool keySpan(const CameraDesc& camera, double& t0, double& t1) {
  bool animated = false;
  for (const auto* keys : {&camera.position.keys, &camera.lookAt.keys, &camera.up.keys})
    if (keys->size() > 1) {
      t0 = animated ? std::min(t0, keys->front().time) : keys->front().time;
      t1 = animated ? std::max(t1, keys->back().time) : keys->back().time;
      animated = true;
    }
  return animated;
}

}  // namespace

void buildCameraRoll(CameraDesc& camera, double fps) {
  CameraRoll roll;
  roll.fps = fps;
  double t0 = 0, t1 = 0;
  const bool animated = keySpan(camera, t0, t1);
  roll.t0 = t0;
  roll.step = 1.0 / (4.0 * fps);
  roll.points = animated ? static_cast<size_t>(std::ceil((t1 - t0) / roll.step)) + 1 : 1;
  if (roll.points > kMaxRollPoints) {
    roll.points = kMaxRollPoints;
    roll.step = (t1 - t0) / static_cast<double>(kMaxRollPoints - 1);
  }
  // The view before the first grid point that has one: the first that has one.
  glm::dvec3 forward(0, 1, 0);
  for (size_t k = 0; k < roll.points; ++k) {
    const double t = gridTime(roll, k, t1);
    if (viewDirection(camera, t, evaluateVector(camera.position, t), forward)) break;
  }
  // Walk the grid once, carrying the right vector; keep what a query cannot recompute.
  glm::dvec3 right(0), previousForward = forward;
  int sign = 1;
  bool fallback = true;  // every point so far at the pole: the right is anyPerpendicular's
  for (size_t k = 0; k < roll.points; ++k) {
    const double t = gridTime(roll, k, t1);
    if (!viewDirection(camera, t, evaluateVector(camera.position, t), forward)) roll.heldForward[k] = forward;
    const glm::dvec3 up = upAt(camera, t);
    const glm::dvec3 r = glm::cross(forward, up);
    const double len = glm::length(r);
    // The sign is carried from the point before, unless the view turned by more than 90°
    // in one step: the camera went through its look_at point and now looks back, and a
    // camera operator turns round rather than upside down, so it starts afresh.
    const bool fresh = k == 0 || glm::dot(forward, previousForward) < 0;
    fallback &= len < kDegenerate;
    if (fallback) roll.fallbackPoints = k + 1;
    if (len < kDegenerate) {  // at the pole: carry the previous right over
      right = k == 0 ? anyPerpendicular(forward) : continuousRight(forward, up, right);
      roll.poleRight[k] = right;
    } else {
      const glm::dvec3 n = r / len;
      const int s = fresh || glm::dot(n, right) >= 0 ? 1 : -1;
      if (s != sign) roll.signChanges.push_back(k), sign = s;
      right = static_cast<double>(s) * n;
    }
    previousForward = forward;
  }
  camera.roll = std::move(roll);
}

double evaluateScalar(const ScalarTrack& track, double time) { return evaluateVector(track.track, time).x; }

bool cameraRollBuilt(const CameraDesc& camera, double fps) { return camera.roll.fps == fps && camera.roll.points > 0; }

CameraState evaluateCamera(const CameraDesc& camera, double time, double fps) {
  CameraState state;
  // A Catmull-Rom track may overshoot its keys: the lens stays a lens.
  state.fovDegrees = std::clamp(evaluateScalar(camera.fov, time), 1e-3, 179.0);
  state.position = evaluateVector(camera.position, time);
  state.apertureRadius = std::max(0.0, evaluateScalar(camera.apertureRadius, time));
  // In focus: the distance given, else look_at's at this time (never 0: a camera at its
  // look_at keeps a focus a hair in front of it).
  state.focusDistance = camera.focusDistance ? std::max(evaluateScalar(*camera.focusDistance, time), 1e-6)
                        : camera.useOrientation ? 1.0
                                                : std::max(glm::length(evaluateVector(camera.lookAt, time) - state.position), 1e-6);
  if (camera.useOrientation) {
    const glm::dquat q = evaluateRotation(camera.orientation, time);
    state.forward = rotatePoint(q, {0, 1, 0});
    state.up = rotatePoint(q, {0, 0, 1});
    state.right = glm::cross(state.forward, state.up);
    return state;
  }
  CameraDesc built;
  const CameraRoll* roll = &camera.roll;
  if (!cameraRollBuilt(camera, fps)) {  // not built, or its tracks changed
    built = camera;
    buildCameraRoll(built, fps);
    roll = &built.roll;
  }
  // The grid point at or before `time` decides the sign: its right vector, recomputed
  // from the tracks (or kept, at the pole), then carried to `time`.
  double t0 = 0, t1 = 0;
  keySpan(camera, t0, t1);
  const double k = std::floor((time - roll->t0) / roll->step);
  const size_t i = k <= 0 ? 0 : std::min(roll->points - 1, static_cast<size_t>(k));
  glm::dvec3 gridRight;
  glm::dvec3 f(0, 1, 0);  // the grid point's view; every grid point without one is in heldForward
  const double ti = gridTime(*roll, i, t1);
  if (const auto held = roll->heldForward.find(i); held != roll->heldForward.end()) f = held->second;
  else viewDirection(camera, ti, evaluateVector(camera.position, ti), f);
  if (const auto pole = roll->poleRight.find(i); pole != roll->poleRight.end()) {
    gridRight = pole->second;
  } else {
    const glm::dvec3 r = glm::cross(f, upAt(camera, ti));
    const size_t changes = static_cast<size_t>(std::upper_bound(roll->signChanges.begin(), roll->signChanges.end(), i) -
                                               roll->signChanges.begin());
    gridRight = (changes % 2 ? -1.0 : 1.0) * (r / glm::length(r));
  }
  if (!viewDirection(camera, time, state.position, state.forward)) {
    // Where position meets look_at: the view held at (or last before) the grid point.
    auto held = roll->heldForward.upper_bound(i);
    const bool atGrid = held != roll->heldForward.begin() && std::prev(held)->first == i;
    if (atGrid) state.forward = std::prev(held)->second;
    else {
      const double ti = gridTime(*roll, i, t1);
      if (!viewDirection(camera, ti, evaluateVector(camera.position, ti), state.forward)) state.forward = glm::dvec3(0, 1, 0);
    }
  }
  // The view turned by more than 90° since the grid point (the camera went through its
  // look_at point and looks back): the roll starts afresh, upright, as the grid's next
  // point does (buildCameraRoll).
  if (glm::dot(state.forward, f) < 0) {
    const glm::dvec3 r = glm::cross(state.forward, upAt(camera, time));
    if (glm::length(r) >= kDegenerate) gridRight = r / glm::length(r);
  }
  state.right = continuousRight(state.forward, upAt(camera, time), gridRight);
  state.up = glm::normalize(glm::cross(state.right, state.forward));
  return state;
}

bool isVisible(const ObjectState& o) {
  return std::abs(o.scale.x) >= kZeroScale && std::abs(o.scale.y) >= kZeroScale && std::abs(o.scale.z) >= kZeroScale;
}

namespace {
/// The largest distance from the origin of a point of `shape` (in object space).
double shapeRadius(const ShapeDesc& shape) {
  double r = 0;
  for (const glm::dvec2& p : shape.profile) r = std::max(r, glm::length(p));
  return 1.5 * r;  // a smooth curve may bulge past its points
}

std::string shortNumber(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}
}  // namespace

std::optional<FrameProblem> cameraProblem(const SceneDesc& scene, const CameraState& c) {
  auto finite = [](const glm::dvec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); };
  auto farthest = [](const glm::dvec3& v) { return std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)}); };
  if (!finite(c.position) || !finite(c.forward) || !finite(c.right) || !finite(c.up))
    return FrameProblem{"the camera is not finite (check its keys)", -1, scene.camera.loc};
  if (farthest(c.position) > kMaxCoordinate)
    return FrameProblem{"the camera is " + shortNumber(farthest(c.position)) + " from the origin, beyond the ±1e15 Spindle traces",
                        -1, scene.camera.loc};
  return std::nullopt;
}

std::optional<FrameProblem> objectProblem(const SceneDesc& scene, size_t i, const ObjectState& o) {
  auto finite = [](const glm::dvec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); };
  auto farthest = [](const glm::dvec3& v) { return std::max({std::abs(v.x), std::abs(v.y), std::abs(v.z)}); };
  const glm::dmat4& m = o.worldFromObject;
  bool ok = std::isfinite(m[3].w);
  for (int col = 0; col < 4; ++col) ok &= finite(glm::dvec3(m[col]));
  const ObjectDesc& desc = scene.objects[i];
  if (!ok)
    return FrameProblem{"object '" + desc.name + "' has a transform that is not finite (check its keys)", static_cast<int>(i), desc.loc};
  // The farthest its surface can reach: the translation plus the linear part's largest
  // stretch (at most its Frobenius norm) times the shape's radius.
  const glm::dmat3 linear(m);
  const double stretch = std::sqrt(glm::dot(linear[0], linear[0]) + glm::dot(linear[1], linear[1]) + glm::dot(linear[2], linear[2]));
  const double reach = farthest(glm::dvec3(m[3])) + stretch * shapeRadius(scene.shapes[static_cast<size_t>(desc.shape)]);
  if (!(reach <= kMaxCoordinate))
    return FrameProblem{"object '" + desc.name + "' reaches " + shortNumber(reach) +
                            " from the origin, beyond the ±1e15 Spindle traces (check its translation and scale keys)",
                        static_cast<int>(i), desc.loc};
  return std::nullopt;
}

std::optional<FrameProblem> frameProblem(const SceneDesc& scene, const FrameState& state) {
  if (auto p = cameraProblem(scene, state.camera)) return p;
  for (size_t i = 0; i < state.objects.size(); ++i)
    if (isVisible(state.objects[i]))
      if (auto p = objectProblem(scene, i, state.objects[i])) return p;
  return std::nullopt;
}

FrameState evaluate(const SceneDesc& scene, double frame) {
  FrameState state;
  state.frame = frame;
  state.time = scene.timeOfFrame(frame);
  state.camera = evaluateCamera(scene.camera, state.time, scene.fps);
  state.objects.reserve(scene.objects.size());
  for (const ObjectDesc& object : scene.objects) state.objects.push_back(evaluateObject(object, state.time));
  return state;
}

glm::dmat4 composeWorldFromObject(const glm::dquat& rotation, const glm::dvec3& translation, const glm::dvec3& scale,
                                  const glm::dvec3& pivot) {
  // T · R · S about the pivot: move the pivot to the origin, scale, rotate, move it back.
  return glm::translate(glm::dmat4(1), translation + pivot) * glm::mat4_cast(rotation) * glm::scale(glm::dmat4(1), scale) *
         glm::translate(glm::dmat4(1), -pivot);
}

ObjectState evaluateObject(const ObjectDesc& object, double time) {
  ObjectState o;
  o.rotation = evaluateRotation(object.rotation, time);
  o.translation = evaluateVector(object.translation, time);
  o.scale = evaluateVector(object.scale, time);
  o.worldFromObject = composeWorldFromObject(o.rotation, o.translation, o.scale, object.pivot);
  return o;
}

double shapeReach(const ShapeDesc& shape) { return shapeRadius(shape); }

}  // namespace spindle
