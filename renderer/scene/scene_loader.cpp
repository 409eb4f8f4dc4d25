// Scene file → SceneDesc. Every value is checked where it is read, and every error
// names the file, line and column of the offending node.
#include "spindle/scene/scene_loader.h"

#include <cerrno>
#include <charconv>
#include <cstring>
#include <filesystem>
#include <cmath>
#include <fstream>
#include <algorithm>
#include <initializer_list>
#include <set>
#include <sstream>

#include "spindle/animation/animation.h"
#include "spindle/scene/frame_spec.h"
#include "spindle/geometry/profile.h"
#include "scene/yaml_document.h"

namespace spindle {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDegrees = kPi / 180;

size_t editDistance(std::string_view a, std::string_view b) {
  std::vector<size_t> row(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    size_t diag = row[0];
    row[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] != b[j - 1])});
      diag = up;
    }
  }
  return row[b.size()];
}

std::uint64_t fnv1a(const std::string& bytes) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : bytes) h = (h ^ c) * 1099511628211ull;
  return h;
}

using Keys = std::initializer_list<std::string_view>;

class Loader {
 public:
  explicit Loader(std::string file) : file_(std::move(file)) {}

  SceneDesc load(const YamlNode& root);

 private:
  // ---- errors and basic types ------------------------------------------------------
  SourceLoc loc(const YamlNode& n) const { return {file_, n.line, n.col}; }
  [[noreturn]] void fail(const YamlNode& n, const std::string& what) const { throw SceneError(loc(n), what); }

  static std::string kindName(const YamlNode& n) {
    switch (n.kind) {
      case YamlNode::Kind::Null: return "nothing";
      case YamlNode::Kind::Scalar: return "'" + n.text + "'";
      case YamlNode::Kind::Sequence: return "a list";
      case YamlNode::Kind::Map: return "a map";
    }
    return "?";
  }

  /// Checks that `n` is a map whose keys are all in `allowed`.
  const YamlNode& map(const YamlNode& n, const std::string& what, Keys allowed) const {
    if (!n.isMap()) fail(n, what + ": expected a map, got " + kindName(n));
    for (const auto& key : n.keys) {
      bool known = false;
      for (auto a : allowed) known |= key->text == a;
      if (known) continue;
      std::string msg = "unknown key '" + key->text + "' in " + what;
      std::string best;
      size_t bestDistance = 3;
      for (auto a : allowed) {
        const size_t d = editDistance(key->text, a);
        if (d < bestDistance) bestDistance = d, best = std::string(a);
      }
      if (!best.empty()) msg += " (did you mean '" + best + "'?)";
      msg += "; expected one of:";
      for (auto a : allowed) msg += " " + std::string(a);
      fail(*key, msg);
    }
    return n;
  }

  static const YamlNode* find(const YamlNode& m, std::string_view key) {
    for (size_t i = 0; i < m.keys.size(); ++i)
      if (m.keys[i]->text == key) return m.items[i].get();
    return nullptr;
  }
  const YamlNode& required(const YamlNode& m, std::string_view key, const std::string& what) const {
    if (const YamlNode* n = find(m, key)) return *n;
    fail(m, what + ": missing required key '" + std::string(key) + "'");
  }

  double number(const YamlNode& n, const std::string& what) const {
    if (!n.isScalar() || n.quoted) fail(n, what + ": expected a number, got " + kindName(n));
    const std::string& s = n.text;
    double value = 0;
    const char* begin = s.data();
    const char* end = s.data() + s.size();
    if (begin != end && *begin == '+') ++begin;
    auto [ptr, ec] = std::from_chars(begin, end, value);
    if (ec == std::errc::result_out_of_range) fail(n, what + ": number out of range: " + s);
    if (ec != std::errc() || ptr != end || s.empty()) fail(n, what + ": expected a number, got " + kindName(n));
    if (!std::isfinite(value)) fail(n, what + ": must be a finite number, got " + s);
    return value;
  }
  double number(const YamlNode& n, const std::string& what, double lo, double hi, bool loOpen = false) const {
    const double v = number(n, what);
    if (v < lo || v > hi || (loOpen && v == lo)) {
      std::ostringstream msg;
      msg << what << ": " << n.text << " is out of range " << (loOpen ? "(" : "[") << lo << ", " << hi << "]";
      fail(n, msg.str());
    }
    return v;
  }
  long long integer(const YamlNode& n, const std::string& what, long long lo, long long hi) const {
    if (!n.isScalar() || n.quoted) fail(n, what + ": expected an integer, got " + kindName(n));
    long long value = 0;
    const char* begin = n.text.data();
    const char* end = begin + n.text.size();
    if (begin != end && *begin == '+') ++begin;
    auto [ptr, ec] = std::from_chars(begin, end, value);
    if (ec != std::errc() || ptr != end || n.text.empty())
      fail(n, what + ": expected an integer, got " + kindName(n));
    if (value < lo || value > hi)
      fail(n, what + ": " + n.text + " is out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return value;
  }
  bool boolean(const YamlNode& n, const std::string& what) const {
    if (n.isScalar() && !n.quoted) {
      if (n.text == "true") return true;
      if (n.text == "false") return false;
    }
    fail(n, what + ": expected true or false, got " + kindName(n));
  }
  std::string string(const YamlNode& n, const std::string& what) const {
    if (!n.isScalar() || n.text.empty()) fail(n, what + ": expected a name, got " + kindName(n));
    return n.text;
  }
  template <int N>
  glm::vec<N, double> vec(const YamlNode& n, const std::string& what) const {
    if (!n.isSequence() || n.items.size() != N)
      fail(n, what + ": expected a list of " + std::to_string(N) + " numbers, got " +
                  (n.isSequence() ? "a list of " + std::to_string(n.items.size()) : kindName(n)));
    glm::vec<N, double> v;
    for (int i = 0; i < N; ++i) v[i] = number(*n.items[i], what);
    return v;
  }
  glm::dvec3 nonZero(const YamlNode& n, const std::string& what) const {
    const glm::dvec3 v = vec<3>(n, what);
    if (glm::length(v) < 1e-12) fail(n, what + ": must not be the zero vector");
    return v;
  }
  glm::dvec3 color(const YamlNode& n, const std::string& what) const {
    const glm::dvec3 c = vec<3>(n, what);
    for (int i = 0; i < 3; ++i)
      if (c[i] < 0) fail(n, what + ": colour components must be >= 0");
    return c;
  }
  template <class Enum>
  Enum choice(const YamlNode& n, const std::string& what, std::initializer_list<std::pair<std::string_view, Enum>> options) const {
    if (n.isScalar())
      for (const auto& [name, value] : options)
        if (n.text == name) return value;
    std::string msg = what + ": expected one of";
    for (const auto& o : options) msg += " " + std::string(o.first);
    fail(n, msg + ", got " + kindName(n));
  }

  // ---- scene parts -----------------------------------------------------------------
  double keyTime(const YamlNode& key, const std::string& what) const;
  RotationKey rotationKey(const YamlNode& n, const std::string& what, bool allowTime) const;
  RotationTrack rotationTrack(const YamlNode& n, const std::string& what) const;
  VectorTrack vectorTrack(const YamlNode& n, const std::string& what, glm::dvec3 fallback) const;
  void renderSettings(const YamlNode& n, RenderSettings& r) const;
  CameraDesc camera(const YamlNode& n) const;
  LightDesc light(const YamlNode& n, const std::string& what) const;
  MaterialDesc material(const std::string& name, const YamlNode& n) const;
  ShapeDesc shape(const std::string& name, const YamlNode& n) const;
  int lookup(const YamlNode& n, const std::string& what, const std::vector<std::string>& names) const;

  std::string file_;
  double fps_ = 24;
};

double Loader::keyTime(const YamlNode& key, const std::string& what) const {
  const YamlNode* frame = find(key, "frame");
  const YamlNode* time = find(key, "time");
  if (frame && time) fail(*time, what + ": give either 'frame' or 'time', not both");
  if (frame) return (number(*frame, what + " frame") - 1.0) / fps_;
  if (time) return number(*time, what + " time");
  fail(key, what + ": missing 'frame' (or 'time' in seconds)");
}

RotationKey Loader::rotationKey(const YamlNode& n, const std::string& what, bool isKey) const {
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
    const double len = glm::length(v);
    if (len < 1e-12) fail(*quaternion, what + " quaternion: must not be zero");
    key.q = glm::dquat(v[0] / len, v[1] / len, v[2] / len, v[3] / len);  // [w, x, y, z]
  } else if (axis) {
    const glm::dvec3 a = nonZero(*axis, what + " axis");
    if (!angle) fail(n, what + ": 'axis' needs 'angle' (degrees)");
    key.q = quatFromAxisAngle(a, number(*angle, what + " angle") * kDegrees);
  } else if (euler) {
    const glm::dvec3 e = vec<3>(*euler, what + " euler") * kDegrees;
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

RotationTrack Loader::rotationTrack(const YamlNode& n, const std::string& what) const {
  RotationTrack track;
  if (n.isMap() && !find(n, "keys") && !find(n, "interpolation")) {
    track.keys.push_back(rotationKey(n, what, false));  // a fixed orientation
    return track;
  }
  map(n, what, {"interpolation", "keys"});
  if (const YamlNode* i = find(n, "interpolation"))
    track.interpolation = choice<RotationInterpolation>(
        *i, what + " interpolation",
        {{"slerp", RotationInterpolation::Slerp}, {"nlerp", RotationInterpolation::Nlerp},
         {"step", RotationInterpolation::Step}, {"squad", RotationInterpolation::Squad},
         {"euler", RotationInterpolation::Euler}});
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
    track.keys.push_back(key);
  }
  return track;
}

VectorTrack Loader::vectorTrack(const YamlNode& n, const std::string& what, glm::dvec3 fallback) const {
  VectorTrack track;
  track.fallback = fallback;
  if (n.isSequence()) {
    track.fallback = vec<3>(n, what);  // a fixed value
    return track;
  }
  map(n, what, {"interpolation", "keys"});
  if (const YamlNode* i = find(n, "interpolation"))
    track.interpolation = choice<VectorInterpolation>(
        *i, what + " interpolation",
        {{"linear", VectorInterpolation::Linear}, {"step", VectorInterpolation::Step},
         {"catmull-rom", VectorInterpolation::CatmullRom}});
  const YamlNode& keys = required(n, "keys", what);
  if (!keys.isSequence() || keys.items.empty()) fail(keys, what + " keys: expected a non-empty list of keys");
  for (size_t i = 0; i < keys.items.size(); ++i) {
    const std::string kwhat = what + " key " + std::to_string(i + 1);
    const YamlNode& k = map(*keys.items[i], kwhat, {"frame", "time", "value"});
    VectorKey key;
    key.loc = loc(k);
    key.time = keyTime(k, kwhat);
    key.value = vec<3>(required(k, "value", kwhat), kwhat + " value");
    if (!track.keys.empty() && key.time <= track.keys.back().time)
      fail(k, kwhat + ": keys must be in strictly increasing frame/time order");
    track.keys.push_back(key);
  }
  return track;
}

void Loader::renderSettings(const YamlNode& n, RenderSettings& r) const {
  map(n, "render", {"resolution", "samples", "seed", "max_depth", "passes", "exr", "png"});
  if (const YamlNode* res = find(n, "resolution")) {
    if (!res->isSequence() || res->items.size() != 2) fail(*res, "render resolution: expected [width, height]");
    r.width = static_cast<int>(integer(*res->items[0], "render resolution width", 1, 16384));
    r.height = static_cast<int>(integer(*res->items[1], "render resolution height", 1, 16384));
  }
  if (const YamlNode* s = find(n, "samples")) r.samples = static_cast<int>(integer(*s, "render samples", 1, 65536));
  if (const YamlNode* s = find(n, "seed")) r.seed = static_cast<std::uint64_t>(integer(*s, "render seed", 0, INT64_MAX));
  if (const YamlNode* d = find(n, "max_depth")) r.maxDepth = static_cast<int>(integer(*d, "render max_depth", 0, 16));
  if (const YamlNode* p = find(n, "passes")) {
    if (!p->isSequence()) fail(*p, "render passes: expected a list of depth, normal, albedo, id");
    for (const auto& item : p->items) {
      const int which = choice<int>(*item, "render passes", {{"depth", 0}, {"normal", 1}, {"albedo", 2}, {"id", 3}});
      (which == 0 ? r.passDepth : which == 1 ? r.passNormal : which == 2 ? r.passAlbedo : r.passId) = true;
    }
  }
  if (const YamlNode* e = find(n, "exr")) {
    map(*e, "render exr", {"pixel_type", "compression", "zip_level"});
    if (const YamlNode* t = find(*e, "pixel_type"))
      r.exrPixelType = choice<ExrPixelType>(*t, "render exr pixel_type", {{"half", ExrPixelType::Half}, {"float", ExrPixelType::Float}});
    if (const YamlNode* c = find(*e, "compression"))
      r.exrCompression = choice<std::string>(
          *c, "render exr compression",
          {{"none", "none"}, {"zip", "zip"}, {"zips", "zips"}, {"piz", "piz"}, {"rle", "rle"},
           {"pxr24", "pxr24"}, {"b44", "b44"}, {"b44a", "b44a"}, {"dwaa", "dwaa"}, {"dwab", "dwab"}});
    if (const YamlNode* z = find(*e, "zip_level")) {
      r.exrZipLevel = static_cast<int>(integer(*z, "render exr zip_level", 1, 9));
      if (r.exrCompression != "zip" && r.exrCompression != "zips")
        fail(*z, "render exr zip_level: only for compression zip or zips (here " + r.exrCompression + ")");
    }
  }
  if (const YamlNode* p = find(n, "png")) {
    map(*p, "render png", {"bit_depth", "alpha"});
    if (const YamlNode* b = find(*p, "bit_depth")) r.pngBitDepth = choice<int>(*b, "render png bit_depth", {{"8", 8}, {"16", 16}});
    if (const YamlNode* a = find(*p, "alpha")) r.pngAlpha = boolean(*a, "render png alpha");
  }
}

CameraDesc Loader::camera(const YamlNode& n) const {
  map(n, "camera", {"position", "look_at", "orientation", "up", "fov"});
  CameraDesc c;
  c.loc = loc(n);
  c.position = vectorTrack(required(n, "position", "camera"), "camera position", {0, 0, 0});
  const YamlNode* lookAt = find(n, "look_at");
  const YamlNode* orientation = find(n, "orientation");
  if (lookAt && orientation) fail(*orientation, "camera: give either 'look_at' or 'orientation', not both");
  if (!lookAt && !orientation) fail(n, "camera: missing 'look_at' (or an 'orientation' track)");
  if (lookAt) c.lookAt = vectorTrack(*lookAt, "camera look_at", {0, 0, 0});
  if (orientation) {
    c.orientation = rotationTrack(*orientation, "camera orientation");
    c.useOrientation = true;
  }
  if (const YamlNode* up = find(n, "up")) c.up = nonZero(*up, "camera up");
  if (const YamlNode* fov = find(n, "fov")) c.fovDegrees = number(*fov, "camera fov", 0, 179, true);
  if (lookAt && c.position.keys.empty() && c.lookAt.keys.empty() &&
      glm::length(c.lookAt.fallback - c.position.fallback) < 1e-9)
    fail(*lookAt, "camera: look_at must differ from position");
  return c;
}

LightDesc Loader::light(const YamlNode& n, const std::string& what) const {
  if (!n.isMap()) fail(n, what + ": expected a map");
  LightDesc l;
  l.loc = loc(n);
  l.type = choice<LightType>(required(n, "type", what), what + " type",
                             {{"point", LightType::Point}, {"directional", LightType::Directional}, {"area", LightType::Area}});
  switch (l.type) {
    case LightType::Point: map(n, what + " (point)", {"type", "position", "intensity", "color"}); break;
    case LightType::Directional: map(n, what + " (directional)", {"type", "direction", "intensity", "color"}); break;
    case LightType::Area:
      map(n, what + " (area)", {"type", "shape", "position", "normal", "size", "radius", "intensity", "color", "samples"});
      break;
  }
  if (l.type != LightType::Directional) l.position = vec<3>(required(n, "position", what), what + " position");
  if (l.type == LightType::Directional) l.direction = glm::normalize(nonZero(required(n, "direction", what), what + " direction"));
  if (const YamlNode* i = find(n, "intensity")) l.intensity = number(*i, what + " intensity", 0, 1e12);
  if (const YamlNode* c = find(n, "color")) l.color = color(*c, what + " color");
  if (l.type == LightType::Area) {
    if (const YamlNode* s = find(n, "shape"))
      l.shape = choice<AreaShape>(*s, what + " shape", {{"rectangle", AreaShape::Rectangle}, {"sphere", AreaShape::Sphere}});
    if (l.shape == AreaShape::Rectangle) {
      if (find(n, "radius")) fail(*find(n, "radius"), what + ": 'radius' is for sphere area lights; rectangles take 'size'");
      if (const YamlNode* s = find(n, "size")) {
        l.size = vec<2>(*s, what + " size");
        if (l.size.x <= 0 || l.size.y <= 0) fail(*s, what + " size: must be positive");
      }
      if (const YamlNode* d = find(n, "normal")) l.direction = glm::normalize(nonZero(*d, what + " normal"));
    } else {
      if (find(n, "size")) fail(*find(n, "size"), what + ": 'size' is for rectangle area lights; spheres take 'radius'");
      if (find(n, "normal")) fail(*find(n, "normal"), what + ": 'normal' is for rectangle area lights");
      if (const YamlNode* r = find(n, "radius")) l.radius = number(*r, what + " radius", 0, 1e6, true);
    }
    if (const YamlNode* s = find(n, "samples")) l.samples = static_cast<int>(integer(*s, what + " samples", 1, 1024));
  }
  return l;
}

MaterialDesc Loader::material(const std::string& name, const YamlNode& n) const {
  const std::string what = "material '" + name + "'";
  map(n, what, {"color", "specular", "roughness", "reflectivity"});
  MaterialDesc m;
  m.name = name;
  m.loc = loc(n);
  if (const YamlNode* c = find(n, "color")) m.color = color(*c, what + " color");
  if (const YamlNode* s = find(n, "specular")) m.specular = number(*s, what + " specular", 0, 1);
  if (const YamlNode* r = find(n, "roughness")) m.roughness = number(*r, what + " roughness", 0, 1);
  if (const YamlNode* r = find(n, "reflectivity")) m.reflectivity = number(*r, what + " reflectivity", 0, 1);
  for (int i = 0; i < 3; ++i)
    if (m.color[i] > 1) fail(*find(n, "color"), what + " color: albedo components must be <= 1 (energy conservation)");
  return m;
}

ShapeDesc Loader::shape(const std::string& name, const YamlNode& n) const {
  const std::string what = "shape '" + name + "'";
  map(n, what, {"profile", "closed", "smooth", "sweep", "segments", "tolerance"});
  ShapeDesc s;
  s.name = name;
  s.loc = loc(n);
  const YamlNode& profile = required(n, "profile", what);
  if (!profile.isSequence()) fail(profile, what + " profile: expected a list of [r, z] points");
  for (size_t i = 0; i < profile.items.size(); ++i) {
    const YamlNode& p = *profile.items[i];
    const glm::dvec2 v = vec<2>(p, what + " profile point " + std::to_string(i + 1));
    if (v.x < 0) fail(p, what + " profile point " + std::to_string(i + 1) + ": r must be >= 0 (the profile lies in the half-plane r >= 0)");
    if (!s.profile.empty() && glm::length(v - s.profile.back()) < 1e-12)
      fail(p, what + " profile point " + std::to_string(i + 1) + ": repeats the previous point (a zero-length segment)");
    s.profile.push_back(v);
  }
  if (const YamlNode* c = find(n, "closed")) s.closed = boolean(*c, what + " closed");
  if (const YamlNode* c = find(n, "smooth")) s.smooth = boolean(*c, what + " smooth");
  if (s.profile.size() < 2) fail(profile, what + " profile: needs at least 2 points");
  if (s.closed && s.profile.size() < 3) fail(profile, what + " profile: a closed profile needs at least 3 points");
  if (s.closed && glm::length(s.profile.front() - s.profile.back()) < 1e-12)
    fail(*profile.items.back(), what + " profile: the last point repeats the first; 'closed: true' joins them already");
  if (const YamlNode* sw = find(n, "sweep")) s.sweepDegrees = number(*sw, what + " sweep", 0, 360, true);
  if (const YamlNode* seg = find(n, "segments")) s.segments = static_cast<int>(integer(*seg, what + " segments", 1, 100000));
  if (const YamlNode* t = find(n, "tolerance")) s.tolerance = number(*t, what + " tolerance", 0, 1e6, true);
  // Crossing first: a symmetric bow-tie has no net area, but what is wrong is the crossing.
  if (selfIntersects(s.profile, s.closed))
    fail(profile, what + " profile: the " + (s.closed ? "closed" : "open") + " profile intersects itself");
  if (s.closed && std::abs(signedArea(s.profile)) < 1e-12) fail(profile, what + " profile: the closed profile encloses no area");
  // The smooth curve may overshoot where the points do not: check what will be built.
  const SampledProfile sampled = sampleProfile(s);
  for (const auto& p : sampled.points)
    if (p.x < -1e-9) fail(profile, what + " profile: the smooth curve through these points crosses the axis (r < 0); move points away from r = 0 or use smooth: false");
  if (s.smooth && selfIntersects(sampled.points, s.closed))
    fail(profile, what + " profile: the smooth curve through these points intersects itself; move them apart or use smooth: false");
  return s;
}

int Loader::lookup(const YamlNode& n, const std::string& what, const std::vector<std::string>& names) const {
  const std::string name = string(n, what);
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<int>(i);
  std::string msg = what + ": no such name '" + name + "'";
  if (names.empty()) msg += " (none are defined)";
  else {
    msg += "; defined:";
    for (const auto& k : names) msg += " " + k;
  }
  fail(n, msg);
}

SceneDesc Loader::load(const YamlNode& root) {
  if (root.kind == YamlNode::Kind::Null) fail(root, "the scene file is empty");
  map(root, "scene", {"fps", "frames", "output", "render", "camera", "lights", "materials", "shapes", "objects", "ground", "background", "ambient"});
  SceneDesc scene;
  scene.file = file_;
  if (const YamlNode* f = find(root, "fps")) scene.fps = fps_ = number(*f, "fps", 0, 1000, true);
  if (const YamlNode* f = find(root, "frames")) {
    if (!f->isScalar()) fail(*f, "frames: expected a frame spec such as 1-48");
    try {
      scene.frames.frames = parseFrameSpec(f->text);
      scene.frames.spec = f->text;
    } catch (const UsageError& e) {
      fail(*f, std::string("frames: ") + e.what());
    }
  } else {
    scene.frames.frames = {1};
    scene.frames.spec = "1";
  }
  scene.outputLoc = SourceLoc{file_, 0, 0};
  if (const YamlNode* o = find(root, "output")) scene.output = string(*o, "output"), scene.outputLoc = loc(*o);
  if (const YamlNode* r = find(root, "render")) renderSettings(*r, scene.render);
  scene.camera = camera(required(root, "camera", "scene"));

  if (const YamlNode* lights = find(root, "lights")) {
    if (!lights->isSequence()) fail(*lights, "lights: expected a list of lights");
    for (size_t i = 0; i < lights->items.size(); ++i)
      scene.lights.push_back(light(*lights->items[i], "light " + std::to_string(i + 1)));
  }
  std::vector<std::string> materialNames, shapeNames;
  if (const YamlNode* ms = find(root, "materials")) {
    if (!ms->isMap()) fail(*ms, "materials: expected a map of name: {color: ...}");
    for (size_t i = 0; i < ms->keys.size(); ++i) {
      scene.materials.push_back(material(ms->keys[i]->text, *ms->items[i]));
      materialNames.push_back(ms->keys[i]->text);
    }
  }
  if (const YamlNode* ss = find(root, "shapes")) {
    if (!ss->isMap()) fail(*ss, "shapes: expected a map of name: {profile: ...}");
    for (size_t i = 0; i < ss->keys.size(); ++i) {
      scene.shapes.push_back(shape(ss->keys[i]->text, *ss->items[i]));
      shapeNames.push_back(ss->keys[i]->text);
    }
  }
  if (const YamlNode* g = find(root, "ground")) {
    map(*g, "ground", {"height", "material", "checker"});
    scene.ground.enabled = true;
    if (const YamlNode* h = find(*g, "height")) scene.ground.height = number(*h, "ground height");
    scene.ground.material = lookup(required(*g, "material", "ground"), "ground material", materialNames);
    if (const YamlNode* c = find(*g, "checker")) {
      map(*c, "ground checker", {"size", "material"});
      scene.ground.checkerMaterial = lookup(required(*c, "material", "ground checker"), "ground checker material", materialNames);
      if (const YamlNode* s = find(*c, "size")) scene.ground.checkerSize = number(*s, "ground checker size", 0, 1e6, true);
    }
  }
  if (const YamlNode* b = find(root, "background")) {
    if (b->isSequence()) {
      scene.background.top = scene.background.bottom = color(*b, "background");
    } else {
      map(*b, "background", {"top", "bottom"});
      scene.background.top = color(required(*b, "top", "background"), "background top");
      scene.background.bottom = color(required(*b, "bottom", "background"), "background bottom");
    }
  }
  if (const YamlNode* a = find(root, "ambient")) scene.ambient = color(*a, "ambient");
  if (const YamlNode* objects = find(root, "objects")) {
    if (!objects->isSequence()) fail(*objects, "objects: expected a list of objects");
    std::set<std::string> names;
    for (size_t i = 0; i < objects->items.size(); ++i) {
      const YamlNode& on = *objects->items[i];
      const std::string what = "object " + std::to_string(i + 1);
      map(on, what, {"name", "shape", "material", "rotation", "translation", "scale", "pivot"});
      ObjectDesc o;
      o.loc = loc(on);
      o.name = string(required(on, "name", what), what + " name");
      if (!names.insert(o.name).second) fail(*find(on, "name"), what + ": duplicate object name '" + o.name + "'");
      const std::string owhat = "object '" + o.name + "'";
      o.shape = lookup(required(on, "shape", owhat), owhat + " shape", shapeNames);
      if (const YamlNode* m = find(on, "material")) o.material = lookup(*m, owhat + " material", materialNames);
      if (const YamlNode* r = find(on, "rotation")) o.rotation = rotationTrack(*r, owhat + " rotation");
      if (const YamlNode* p = find(on, "pivot")) o.pivot = vec<3>(*p, owhat + " pivot");
      if (const YamlNode* t = find(on, "translation")) o.translation = vectorTrack(*t, owhat + " translation", {0, 0, 0});
      o.scale.fallback = {1, 1, 1};
      // Any scale, zero (the object vanishes) and negative (a mirror image) included.
      if (const YamlNode* s = find(on, "scale")) o.scale = vectorTrack(*s, owhat + " scale", {1, 1, 1});
      scene.objects.push_back(std::move(o));
    }
  }
  return scene;
}

std::string readFile(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError("cannot read scene file '" + path + "': it is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot open scene file '" + path + "': " + std::strerror(errno));
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError("cannot read scene file '" + path + "'");
  return ss.str();
}

}  // namespace

SceneDesc loadSceneFromString(const std::string& text, const std::string& name) {
  const auto root = parseYaml(text, name);
  SceneDesc scene = Loader(name).load(*root);
  scene.contentHash = fnv1a(text);
  buildCameraRoll(scene.camera, scene.fps);
  return scene;
}

SceneDesc loadSceneFile(const std::string& path) { return loadSceneFromString(readFile(path), path); }

}  // namespace spindle
