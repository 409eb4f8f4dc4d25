#include "spindle/animation/motion.h"

#include <algorithm>
#include <cmath>

#include "spindle/animation/interpolation.h"
#include "spindle/support/constants.h"

namespace spindle {

namespace {

/// Samples that look for motion, and for where a scale passes through zero.
constexpr int kProbes = 64;
/// Halvings of a stretch whose track 128 steps cannot follow (a wheel spinning for many
/// turns in one shutter): at most 2^6 instances of 128 steps.
constexpr int kMaxSplits = 6;

double rotationDegrees(const glm::dquat& a, const glm::dquat& b) {
  return 2 * std::acos(std::min(1.0, std::abs(quatDot(a, b)))) * 180 / kPi;
}

double largestScale(const ObjectState& s) { return std::max({std::abs(s.scale.x), std::abs(s.scale.y), std::abs(s.scale.z)}); }

/// An upper bound on how far any point within `reach` of the object-space origin lies
/// between the two transforms: |ΔL|_F · reach + |Δt|.
double displacement(const glm::dmat4& a, const glm::dmat4& b, double reach) {
  double linear = 0;
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) linear += (a[c][r] - b[c][r]) * (a[c][r] - b[c][r]);
  return std::sqrt(linear) * reach + glm::length(glm::dvec3(a[3]) - glm::dvec3(b[3]));
}

template <class Track>
void addKeyTimes(const Track& track, std::vector<double>& out) {
  for (const auto& k : track.keys) out.push_back(k.time);
}

class ObjectSampler {
 public:
  ObjectSampler(const SceneDesc& scene, const ObjectDesc& desc, double open, double close, const MotionTolerance& tol)
      : scene_(scene), desc_(desc), open_(open), close_(close), tol_(tol),
        reach_(shapeReach(scene.shapes[static_cast<size_t>(desc.shape)])) {
    std::vector<double> seconds;
    addKeyTimes(desc.rotation, seconds);
    addKeyTimes(desc.translation, seconds);
    addKeyTimes(desc.scale, seconds);
    const double t0 = shutterSeconds(scene, open, close, 0), t1 = shutterSeconds(scene, open, close, 1);
    for (double t : seconds)
      if (t > t0 && t < t1) keys_.push_back((t - t0) / (t1 - t0));
    std::sort(keys_.begin(), keys_.end());
    keys_.erase(std::unique(keys_.begin(), keys_.end()), keys_.end());
  }

  ObjectState at(double u) const { return evaluateObject(desc_, shutterSeconds(scene_, open_, close_, u)); }
  /// The rotation's angle as written (interpolation axis_angle; else 0), in degrees: a
  /// wheel's whole turns, which its rotations alone cannot tell from standing still.
  double writtenDegrees(double u) const {
    return writtenAngle(desc_.rotation, shutterSeconds(scene_, open_, close_, u)) / kRadiansPerDegree;
  }

  /// -1 where the object counts as vanished, else the signs of its scale as three bits:
  /// a stretch of one signature can be interpolated without passing through zero.
  int signature(const ObjectState& s) const {
    int bits = 0;
    for (int c = 0; c < 3; ++c) {
      if (!(std::abs(s.scale[c]) >= threshold_)) return -1;
      bits |= (s.scale[c] < 0 ? 1 : 0) << c;
    }
    return bits;
  }

  bool isStatic() const {
    if (writtenDegrees(0) != writtenDegrees(1)) return false;
    const glm::dmat4 first = at(0).worldFromObject;
    for (int k = 1; k <= kProbes; ++k)
      if (at(static_cast<double>(k) / kProbes).worldFromObject != first) return false;
    for (double u : keys_)
      if (at(u).worldFromObject != first) return false;
    return true;
  }

  std::vector<MotionSegment> segments() {
    // A scale below a millionth of the largest in the shutter counts as vanished.
    double largest = 0;
    for (int k = 0; k <= kProbes; ++k) largest = std::max(largest, largestScale(at(static_cast<double>(k) / kProbes)));
    for (double u : keys_) largest = std::max(largest, largestScale(at(u)));
    threshold_ = std::max(kZeroScale, 1e-6 * largest);
    // One segment over the whole shutter where it can: keys inside it are check points
    // of the steps, not boundaries (an instance over part of the shutter costs more).
    std::vector<MotionSegment> out;
    for (const auto& [a, b] : visibleStretches(0, 1)) fit(a, b, 0, out);
    return out;
  }

 private:
  /// The last time in (lo, hi] where signature is still `sig`, knowing it is at lo and
  /// not at hi (or the first, when `fromRight`).
  double boundary(double lo, double hi, int sig, bool fromRight) const {
    for (int it = 0; it < 48; ++it) {
      const double mid = 0.5 * (lo + hi);
      const bool same = signature(at(mid)) == sig;
      if (same != fromRight) lo = mid;
      else hi = mid;
    }
    return fromRight ? hi : lo;
  }

  /// The stretches of [a, b] where the object is visible with one signature of scale.
  std::vector<std::pair<double, double>> visibleStretches(double a, double b) const {
    std::vector<double> u;
    std::vector<int> sig;
    for (int k = 0; k <= kProbes; ++k) {
      u.push_back(k == kProbes ? b : a + (b - a) * k / kProbes);
      sig.push_back(signature(at(u.back())));
    }
    std::vector<std::pair<double, double>> out;
    for (size_t k = 0; k < u.size();) {
      if (sig[k] < 0) {
        ++k;
        continue;
      }
      const double start = k == 0 ? a : boundary(u[k - 1], u[k], sig[k], true);
      size_t j = k;
      while (j + 1 < u.size() && sig[j + 1] == sig[k]) ++j;
      const double end = j + 1 == u.size() ? b : boundary(u[j], u[j + 1], sig[k], false);
      if (end > start) out.emplace_back(start, end);
      k = j + 1;
    }
    return out;
  }

  /// Whether n steps over [a, b] follow the track within the tolerance; fills `steps`.
  bool fits(double a, double b, int n, std::vector<ObjectState>& steps) const {
    steps.clear();
    for (int k = 0; k <= n; ++k) steps.push_back(at(k == n ? b : a + (b - a) * k / n));
    const int sig = signature(steps.front());
    double size = 0;
    for (const ObjectState& s : steps) {
      if (signature(s) != sig) return false;
      size = std::max(size, largestScale(s) * reach_);
    }
    const double dt = (b - a) / n;
    for (int k = 0; k < n; ++k) {
      if (rotationDegrees(steps[k].rotation, steps[k + 1].rotation) > kMaxStepDegrees) return false;
      const double t0 = a + dt * k;
      if (std::abs(writtenDegrees(t0 + dt) - writtenDegrees(t0)) > kMaxStepDegrees) return false;
      std::vector<double> checks{0.25, 0.5, 0.75};
      for (double key : keys_)
        if (key > t0 && key < t0 + dt) checks.push_back((key - t0) / dt);
      for (double f : checks) {
        const ObjectState truth = at(t0 + dt * f);
        const ObjectState path = interpolateSteps(steps[k], steps[k + 1], desc_.pivot, f);
        if (rotationDegrees(truth.rotation, path.rotation) > tol_.degrees) return false;
        if (displacement(truth.worldFromObject, path.worldFromObject, reach_) > tol_.relative * size) return false;
      }
    }
    return true;
  }

  void fit(double a, double b, int depth, std::vector<MotionSegment>& out) const {
    std::vector<ObjectState> steps;
    for (int n = 1; n < kMaxTimeSteps; n *= 2)
      if (fits(a, b, n, steps)) {
        out.push_back(MotionSegment{a, b, steps});
        return;
      }
    if (depth < kMaxSplits) {
      // Split at the key nearest the middle, whose kink then falls on a step; else in half.
      double split = 0.5 * (a + b);
      double best = 0.5 * (b - a);
      for (double key : keys_)
        if (key > a && key < b && std::abs(key - 0.5 * (a + b)) < best) best = std::abs(key - 0.5 * (a + b)), split = key;
      fit(a, split, depth + 1, out);
      fit(split, b, depth + 1, out);
      return;
    }
    // Past every split: the closest it can get, unless a step vanished or flipped.
    const int sig = signature(steps.front());
    for (const ObjectState& s : steps)
      if (signature(s) != sig) return;  // left out of these few samples
    out.push_back(MotionSegment{a, b, steps});
  }

  const SceneDesc& scene_;
  const ObjectDesc& desc_;
  double open_, close_;
  MotionTolerance tol_;
  double reach_;
  double threshold_ = kZeroScale;
  std::vector<double> keys_;  // key times inside the shutter, in shutter time
};

}  // namespace

double shutterSeconds(const SceneDesc& scene, double openFrame, double closeFrame, double u) {
  return scene.timeOfFrame(openFrame + (closeFrame - openFrame) * u);
}

ObjectMotion objectMotion(const SceneDesc& scene, size_t index, double openFrame, double closeFrame,
                          const MotionTolerance& tolerance) {
  ObjectMotion motion;
  const ObjectDesc& desc = scene.objects[index];
  if (desc.rotation.keys.size() <= 1 && desc.translation.keys.size() <= 1 && desc.scale.keys.size() <= 1) return motion;  // never moves
  ObjectSampler sampler(scene, desc, openFrame, closeFrame, tolerance);
  if (sampler.isStatic()) return motion;
  motion.moves = true;
  motion.segments = sampler.segments();
  return motion;
}

ObjectState interpolateSteps(const ObjectState& a, const ObjectState& b, const glm::dvec3& pivot, double u) {
  ObjectState s;
  s.rotation = slerp(a.rotation, b.rotation, u);
  s.translation = a.translation + (b.translation - a.translation) * u;
  s.scale = a.scale + (b.scale - a.scale) * u;
  s.worldFromObject = composeWorldFromObject(s.rotation, s.translation, s.scale, pivot);
  return s;
}

std::optional<ObjectState> motionAt(const ObjectMotion& motion, const glm::dvec3& pivot, double u) {
  for (const MotionSegment& seg : motion.segments) {
    if (u < seg.start || u > seg.end) continue;
    const double n = static_cast<double>(seg.steps.size() - 1);
    const double x = seg.end > seg.start ? (u - seg.start) / (seg.end - seg.start) * n : 0;
    const size_t k = std::min(static_cast<size_t>(std::max(0.0, std::floor(x))), seg.steps.size() - 2);
    return interpolateSteps(seg.steps[k], seg.steps[k + 1], pivot, x - static_cast<double>(k));
  }
  return std::nullopt;
}

namespace {

CameraState lerpCamera(const CameraState& a, const CameraState& b, double f) {
  CameraState c;
  c.position = a.position + (b.position - a.position) * f;
  c.forward = a.forward + (b.forward - a.forward) * f;
  c.right = a.right + (b.right - a.right) * f;
  c.up = a.up + (b.up - a.up) * f;
  c.fovDegrees = a.fovDegrees + (b.fovDegrees - a.fovDegrees) * f;
  c.apertureRadius = a.apertureRadius + (b.apertureRadius - a.apertureRadius) * f;
  c.focusDistance = a.focusDistance + (b.focusDistance - a.focusDistance) * f;
  return c;
}

bool sameCamera(const CameraState& a, const CameraState& b) {
  return a.position == b.position && a.forward == b.forward && a.right == b.right && a.up == b.up &&
         a.fovDegrees == b.fovDegrees && a.apertureRadius == b.apertureRadius && a.focusDistance == b.focusDistance;
}

/// Whether the linear interpolation `path` stays within what a tenth of a pixel or so
/// can show: 1e-4 radians of view, 1e-4 of the focus distance in position, 1e-4 of the lens.
bool closeCamera(const CameraState& truth, const CameraState& path) {
  auto angle = [](const glm::dvec3& a, const glm::dvec3& b) {
    return std::acos(std::clamp(glm::dot(glm::normalize(a), glm::normalize(b)), -1.0, 1.0));
  };
  const double scale = std::max(1.0, truth.focusDistance);
  return angle(truth.forward, path.forward) <= 1e-4 && angle(truth.up, path.up) <= 1e-4 && angle(truth.right, path.right) <= 1e-4 &&
         glm::length(truth.position - path.position) <= 1e-4 * scale &&
         std::abs(truth.fovDegrees - path.fovDegrees) <= 1e-4 * truth.fovDegrees &&
         std::abs(truth.apertureRadius - path.apertureRadius) <= 1e-4 * std::max(truth.apertureRadius, 1e-9) &&
         std::abs(truth.focusDistance - path.focusDistance) <= 1e-4 * truth.focusDistance;
}

}  // namespace

CameraMotion cameraMotion(const SceneDesc& scene, double openFrame, double closeFrame) {
  auto at = [&](double u) { return evaluateCamera(scene.camera, shutterSeconds(scene, openFrame, closeFrame, u), scene.fps); };
  const double t0 = shutterSeconds(scene, openFrame, closeFrame, 0), t1 = shutterSeconds(scene, openFrame, closeFrame, 1);
  std::vector<double> keys;
  const CameraDesc& c = scene.camera;
  for (const VectorTrack* t : {&c.position, &c.lookAt, &c.up, &c.fov.track, &c.apertureRadius.track})
    for (const VectorKey& k : t->keys) keys.push_back(k.time);
  if (c.focusDistance)
    for (const VectorKey& k : c.focusDistance->track.keys) keys.push_back(k.time);
  for (const RotationKey& k : c.orientation.keys) keys.push_back(k.time);
  std::vector<double> inside;
  for (double t : keys)
    if (t > t0 && t < t1) inside.push_back((t - t0) / (t1 - t0));

  CameraMotion motion;
  const CameraState first = at(0);
  bool moves = false;
  for (int k = 1; k <= kProbes && !moves; ++k) moves = !sameCamera(at(static_cast<double>(k) / kProbes), first);
  for (double u : inside) moves = moves || !sameCamera(at(u), first);
  if (!moves) {
    motion.steps.push_back(first);
    return motion;
  }
  constexpr int kMaxCameraSteps = 4096;
  for (int n = 1;; n *= 2) {
    motion.steps.clear();
    for (int k = 0; k <= n; ++k) motion.steps.push_back(at(static_cast<double>(k) / n));
    if (n >= kMaxCameraSteps) return motion;
    bool ok = true;
    for (int k = 0; k < n && ok; ++k) {
      std::vector<double> checks{0.25, 0.5, 0.75};
      for (double u : inside)
        if (u * n > k && u * n < k + 1) checks.push_back(u * n - k);
      for (double f : checks)
        ok = ok && closeCamera(at((k + f) / n), lerpCamera(motion.steps[k], motion.steps[k + 1], f));
    }
    if (ok) return motion;
  }
}

}  // namespace spindle
