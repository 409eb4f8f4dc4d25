// shapes: the profile curve and how it is revolved, checked as it will be built.
#include "scene/schema/scene_reader.h"

#include <cmath>
#include "spindle/scene/profile.h"

namespace spindle {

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

}  // namespace spindle
