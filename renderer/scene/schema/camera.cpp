// camera: position and look_at (or orientation) tracks, up, fov, the lens (depth of field).
#include "scene/schema/scene_reader.h"

namespace spindle {

CameraDesc SceneReader::camera(const YamlNode& n) const {
  map(n, "camera", {"position", "look_at", "orientation", "up", "fov", "aperture_radius", "focus_distance"});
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
  if (const YamlNode* up = find(n, "up")) {
    c.up = vectorTrack(*up, "camera up", {0, 0, 1});
    if (c.up.keys.empty()) nonZero(*up, "camera up");
    for (const VectorKey& k : c.up.keys)
      if (glm::length(k.value) < 1e-12) throw SceneError(k.loc, "camera up key: must not be zero");
  }
  if (const YamlNode* fov = find(n, "fov")) c.fov = scalarTrack(*fov, "camera fov", 0, 179, true);
  if (const YamlNode* a = find(n, "aperture_radius")) c.apertureRadius = scalarTrack(*a, "camera aperture_radius", 0, 1e6);
  if (const YamlNode* f = find(n, "focus_distance")) c.focusDistance = scalarTrack(*f, "camera focus_distance", 0, 1e15, true);
  bool aperture = c.apertureRadius.track.fallback.x > 0;
  for (const VectorKey& k : c.apertureRadius.track.keys) aperture |= k.value.x > 0;
  if (orientation && aperture && !c.focusDistance)
    fail(*find(n, "aperture_radius"), "camera: an 'orientation' camera with an aperture needs 'focus_distance' (it has no look_at to focus on)");
  if (lookAt && c.position.keys.empty() && c.lookAt.keys.empty() &&
      glm::length(c.lookAt.fallback - c.position.fallback) < 1e-9)
    fail(*lookAt, "camera: look_at must differ from position");
  return c;
}

}  // namespace spindle
