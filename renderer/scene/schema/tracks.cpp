// Keyed tracks: a rotation track (keys in any orientation form) and a vector track.
#include "scene/schema/scene_reader.h"

#include <algorithm>
#include <cmath>

#include "spindle/scene/rotation.h"
#include "spindle/support/constants.h"

namespace spindle {

double SceneReader::keyTime(const YamlNode& key, const std::string& what) const {
  const YamlNode* frame = find(key, "frame");
  const YamlNode* time = find(key, "time");
  if (frame && time) fail(*time, what + ": give either 'frame' or 'time', not both");
  if (frame) return (number(*frame, what + " frame") - 1.0) / fps_;
  if (time) return number(*time, what + " time");
  fail(key, what + ": missing 'frame' (or 'time' in seconds)");
}

RotationKey SceneReader::rotationKey(const YamlNode& n, const std::string& what, bool isKey) const {
  if (isKey)
    map(n, what, {"frame", "time", "quaternion", "axis", "angle", "euler", "order", "reflections"});
  else
    map(n, what, {"quaternion", "axis", "angle", "euler", "order", "reflections"});
  RotationKey key;
  key.loc = loc(n);
  if (isKey) key.time = keyTime(n, what);
  const YamlNode* quaternion = find(n, "quaternion");
  const YamlNode* axis = find(n, "axis");
  const YamlNode* angle = find(n, "angle");
  const YamlNode* euler = find(n, "euler");
  const YamlNode* order = find(n, "order");
  const YamlNode* reflections = find(n, "reflections");
  const int forms = (quaternion != nullptr) + (axis != nullptr) + (euler != nullptr) + (reflections != nullptr);
  if (forms == 0)
    fail(n, what + ": give the orientation as one of quaternion: [w,x,y,z], axis: + angle:, "
                   "euler: [a,b,c] (+ order:), reflections: [[n1],[n2]]");
  if (forms > 1) {
    const YamlNode* second = reflections ? reflections : euler ? euler : axis;
    fail(*second, what + ": more than one orientation form in one key; give exactly one");
  }
  if (angle && !axis) fail(*angle, what + ": 'angle' belongs with 'axis'");
  if (order && !euler) fail(*order, what + ": 'order' belongs with 'euler'");
  if (quaternion) {
    const glm::dvec4 v = vec<4>(*quaternion, what + " quaternion");
    if (!(safeLength(v) >= 1e-12)) fail(*quaternion, what + " quaternion: must not be zero");
    key.q = unitQuaternion(v[0], v[1], v[2], v[3]);  // [w, x, y, z]; [1e200, 1e200, 0, 0] as [1, 1, 0, 0]
  } else if (axis) {
    const glm::dvec3 a = nonZero(*axis, what + " axis");
    if (!angle) fail(n, what + ": 'axis' needs 'angle' (degrees)");
    key.axis = unitVector(a);
    key.angleRadians = number(*angle, what + " angle") * kRadiansPerDegree;
    key.q = quatFromAxisAngle(a, key.angleRadians);
  } else if (euler) {
    const glm::dvec3 e = vec<3>(*euler, what + " euler") * kRadiansPerDegree;
    if (order) {
      const auto o = order->isScalar() ? parseEulerOrder(order->text) : std::nullopt;
      if (!o) fail(*order, what + " order: expected one of xyz xzy yxz yzx zxy zyx, got " + kindName(*order));
      key.order = *o;
    }
    key.eulerRadians = e;
    key.q = quatFromEuler(e, key.order);
  } else {
    if (!reflections->isSequence() || reflections->items.size() != 2)
      fail(*reflections, what + " reflections: expected two plane normals [[n1], [n2]]");
    const glm::dvec3 n1 = nonZero(*reflections->items[0], what + " reflections normal 1");
    const glm::dvec3 n2 = nonZero(*reflections->items[1], what + " reflections normal 2");
    key.q = quatFromReflections(n1, n2);
  }
  return key;
}

RotationTrack SceneReader::rotationTrack(const YamlNode& n, const std::string& what) const {
  RotationTrack track;
  if (n.isMap() && !find(n, "keys") && !find(n, "interpolation")) {
    track.keys.push_back(rotationKey(n, what, false));  // a fixed orientation
    return track;
  }
  map(n, what, {"interpolation", "clamp", "keys"});
  if (const YamlNode* i = find(n, "interpolation"))
    track.interpolation = choice<RotationInterpolation>(
        *i, what + " interpolation",
        {{"slerp", RotationInterpolation::Slerp}, {"nlerp", RotationInterpolation::Nlerp},
         {"step", RotationInterpolation::Step}, {"squad", RotationInterpolation::Squad},
         {"euler", RotationInterpolation::Euler}, {"axis_angle", RotationInterpolation::AxisAngle}});
  if (const YamlNode* c = find(n, "clamp")) {
    track.clamp = boolean(*c, what + " clamp");
    if (track.interpolation != RotationInterpolation::Squad)
      fail(*c, what + " clamp: belongs with 'interpolation: squad' (the other rotation interpolations never overshoot a hold)");
  }
  const YamlNode& keys = required(n, "keys", what);
  if (!keys.isSequence() || keys.items.empty()) fail(keys, what + " keys: expected a non-empty list of keys");
  for (size_t i = 0; i < keys.items.size(); ++i) {
    const std::string kwhat = what + " key " + std::to_string(i + 1);
    RotationKey key = rotationKey(*keys.items[i], kwhat, true);
    if (!track.keys.empty() && key.time <= track.keys.back().time)
      fail(*keys.items[i], kwhat + ": keys must be in strictly increasing frame/time order");
    if (track.interpolation == RotationInterpolation::Euler) {
      if (!key.eulerRadians) fail(*keys.items[i], kwhat + ": 'interpolation: euler' needs every key in euler form");
      if (!track.keys.empty() && key.order != track.keys.front().order)
        fail(*keys.items[i], kwhat + ": 'interpolation: euler' needs one order on all keys");
    }
    if (track.interpolation == RotationInterpolation::AxisAngle) {
      if (!key.axis) fail(*keys.items[i], kwhat + ": 'interpolation: axis_angle' needs every key in axis + angle form");
      if (!track.keys.empty() && glm::length(*key.axis - *track.keys.front().axis) > 1e-9)
        fail(*keys.items[i], kwhat + ": 'interpolation: axis_angle' needs one axis on all keys (a negative angle turns the other way)");
    }
    track.keys.push_back(key);
  }
  return track;
}

VectorTrack SceneReader::keyedTrack(const YamlNode& n, const std::string& what, const KeyValueReader& value) const {
  VectorTrack track;
  map(n, what, {"interpolation", "clamp", "keys"});
  if (const YamlNode* i = find(n, "interpolation"))
    track.interpolation = choice<VectorInterpolation>(
        *i, what + " interpolation",
        {{"linear", VectorInterpolation::Linear}, {"step", VectorInterpolation::Step},
         {"catmull-rom", VectorInterpolation::CatmullRom}});
  if (const YamlNode* c = find(n, "clamp")) {
    track.clamp = boolean(*c, what + " clamp");
    if (track.interpolation != VectorInterpolation::CatmullRom)
      fail(*c, what + " clamp: belongs with 'interpolation: catmull-rom' (linear and step never overshoot a key)");
  }
  const YamlNode& keys = required(n, "keys", what);
  if (!keys.isSequence() || keys.items.empty()) fail(keys, what + " keys: expected a non-empty list of keys");
  for (size_t i = 0; i < keys.items.size(); ++i) {
    const std::string kwhat = what + " key " + std::to_string(i + 1);
    const YamlNode& k = map(*keys.items[i], kwhat, {"frame", "time", "value"});
    VectorKey key;
    key.loc = loc(k);
    key.time = keyTime(k, kwhat);
    key.value = value(required(k, "value", kwhat), kwhat + " value");
    if (!track.keys.empty() && key.time <= track.keys.back().time)
      fail(k, kwhat + ": keys must be in strictly increasing frame/time order");
    track.keys.push_back(key);
  }
  return track;
}

VectorTrack SceneReader::vectorTrack(const YamlNode& n, const std::string& what, glm::dvec3 fallback) const {
  if (n.isSequence()) {
    VectorTrack track;
    track.fallback = vec<3>(n, what);  // a fixed value
    return track;
  }
  VectorTrack track = keyedTrack(n, what, [&](const YamlNode& v, const std::string& vwhat) { return vec<3>(v, vwhat); });
  track.fallback = fallback;
  return track;
}

ScalarTrack SceneReader::scalarTrack(const YamlNode& n, const std::string& what, double lo, double hi, bool loOpen) const {
  ScalarTrack out;
  if (!n.isMap()) {
    out.track.fallback.x = number(n, what, lo, hi, loOpen);  // a fixed value
    return out;
  }
  out.track = keyedTrack(n, what, [&](const YamlNode& v, const std::string& vwhat) {
    return glm::dvec3(number(v, vwhat, lo, hi, loOpen), 0, 0);
  });
  return out;
}

}  // namespace spindle
