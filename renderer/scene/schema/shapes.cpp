// shapes: the profile curve and how it is revolved, checked as it will be built.
#include "scene/schema/scene_reader.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include "spindle/scene/profile.h"

namespace spindle {

namespace {
/// 805306368 as "805 M", 6800000 as "6.8 M", 98305 as "98,305".
std::string countText(std::uint64_t n) {
  char text[32];
  if (n >= 10'000'000) std::snprintf(text, sizeof text, "%.0f M", static_cast<double>(n) / 1e6);
  else if (n >= 1'000'000) std::snprintf(text, sizeof text, "%.1f M", static_cast<double>(n) / 1e6);
  else if (n >= 1000) std::snprintf(text, sizeof text, "%llu,%03llu", static_cast<unsigned long long>(n / 1000), static_cast<unsigned long long>(n % 1000));
  else std::snprintf(text, sizeof text, "%llu", static_cast<unsigned long long>(n));
  return text;
}
std::string bytesText(std::uint64_t bytes) {
  char text[32];
  if (bytes >= 1'000'000'000) std::snprintf(text, sizeof text, "%.1f GB", static_cast<double>(bytes) / 1e9);
  else std::snprintf(text, sizeof text, "%.1f MB", static_cast<double>(bytes) / 1e6);
  return text;
}
}  // namespace

ShapeDesc SceneReader::shape(const std::string& name, const YamlNode& n) const {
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
  // A full turn in one segment is a flat strip of zero area, in two a doubled face with
  // its normals in its plane: nothing a camera sees.
  if (const YamlNode* seg = find(n, "segments"); seg && s.sweepDegrees >= 360 && s.segments < 3)
    fail(*seg, what + " segments: a full sweep needs at least 3 (got " + std::to_string(s.segments) +
                   "; 1 or 2 revolve the profile into a flat strip with no inside)");
  bool offAxis = false;
  for (const glm::dvec2& p : s.profile) offAxis |= p.x > 1e-12;
  if (!offAxis)
    fail(profile, what + " profile: every point lies on the axis (r = 0); revolving it makes no surface");
  // Crossing first: a symmetric bow-tie has no net area, but what is wrong is the crossing.
  if (selfIntersects(s.profile, s.closed))
    fail(profile, what + " profile: the " + (s.closed ? "closed" : "open") + " profile intersects itself");
  if (s.closed && std::abs(signedArea(s.profile)) < 1e-12) fail(profile, what + " profile: the closed profile encloses no area");
  // The smooth curve may overshoot where the points do not: check what will be built.
  const SampledProfile sampled = sampleProfile(s);
  // Its size first, before the checks that grow with it (and before anything is meshed
  // from it): a tolerance of 1e-9 asks for about 800 M triangles, more than any machine holds.
  s.triangles = meshTriangles(s, sampled);
  if (const std::uint64_t triangles = s.triangles; triangles > limits_.maxTrianglesPerShape) {
    const YamlNode* tolerance = find(n, "tolerance");
    const YamlNode* segments = find(n, "segments");
    const YamlNode& at = tolerance ? *tolerance : segments ? *segments : n;
    fail(at, what + ": its mesh would have about " + countText(triangles) + " triangles (" + countText(sampled.points.size()) +
                 " points along the profile x " + countText(static_cast<std::uint64_t>(sweepSegments(s))) +
                 " sweep segments), about " + bytesText(triangles * kBytesPerTriangle) + " of memory, beyond the budget of " +
                 countText(limits_.maxTrianglesPerShape) + " triangles a shape: raise its tolerance" +
                 (segments ? " or lower its segments" : "") + ", or give --max-triangles if you mean it");
  }
  for (const auto& p : sampled.points)
    if (p.x < -1e-9) fail(profile, what + " profile: the smooth curve through these points crosses the axis (r < 0); move points away from r = 0 or use smooth: false");
  if (s.smooth && selfIntersects(sampled.points, s.closed))
    fail(profile, what + " profile: the smooth curve through these points intersects itself; move them apart or use smooth: false");
  return s;
}

}  // namespace spindle
