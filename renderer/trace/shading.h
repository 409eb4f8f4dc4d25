#pragma once
// Materials, lights and the background in render-ready form (float, precomputed),
// and the local shading model: Lambert diffuse plus a normalised Blinn-Phong lobe.
#include <algorithm>
#include <cmath>
#include <vector>

#include <glm/glm.hpp>

#include "spindle/scene/scene.h"

namespace spindle {

struct Material {
  glm::vec3 albedo{0.8f};
  float specular = 0, exponent = 1, reflectivity = 0;
  glm::vec3 emission{0};
};

struct Light {
  LightType type = LightType::Point;
  AreaShape shape = AreaShape::Rectangle;
  glm::vec3 position{0}, direction{0, 0, -1};  // direction: travel (directional) or facing (rectangle)
  glm::vec3 edgeU{1, 0, 0}, edgeV{0, 1, 0};     // rectangle edges (full width and height)
  glm::vec3 power{1};                           // colour × intensity
  float radius = 0.5f;
  int samples = 1;  // shadow rays per shading point
  // Area lights as the path integrator sees them: the emitting area and its radiance
  // (one-sided rectangle: power / area; sphere: power / (π R²), so that both give the
  // direct integrator's irradiance).
  float area = 0;
  glm::vec3 radiance{0};
};

/// The sky: `bottom` at and below the horizon, blending to `top` at the zenith. The one
/// definition of its radiance, for the lane loops and the scalar code alike.
struct Background {
  glm::vec3 top, bottom;
  /// The radiance seen along a unit direction whose z is `dz`.
  __attribute__((always_inline)) glm::vec3 at(float dz) const {  // always: see ray_packet.h
    const float t = std::min(std::max(dz, 0.0f), 1.0f);
    return bottom + (top - bottom) * t;
  }
  glm::vec3 radiance(const glm::vec3& dir) const { return at(dir.z); }
};

Material makeMaterial(const MaterialDesc& desc);
Light makeLight(const LightDesc& desc);

/// One light sample seen from point p: the direction to it, the distance (inf for a
/// directional light), and the irradiance it brings on a surface facing it (no cosine
/// of the receiving surface yet; zero when the sample faces away).
struct LightSample {
  glm::vec3 wi{0, 0, 1};
  float distance = 0;
  glm::vec3 irradiance{0};
};
LightSample sampleLight(const Light& light, const glm::vec3& p, float u1, float u2);

/// A point light seen from (px, py, pz): the unit direction to it, 1/d and d². The one
/// definition of a point light, for sampleLight and for the lane loop the packet kernels
/// run for point lights (packet_tracer.cpp): irradiance E = power / d² = power · invD²,
/// and a shadow ray stops at d = d² · invD. Inline, in lane-friendly float arithmetic,
/// so that the lane loop vectorises.
struct PointLightGeometry {
  float wix, wiy, wiz, invD, d2;
};
__attribute__((always_inline)) inline PointLightGeometry pointLightGeometry(const glm::vec3& position, float px, float py, float pz) {
  const float lx = position.x - px, ly = position.y - py, lz = position.z - pz;
  const float d2 = lx * lx + ly * ly + lz * lz;
  const float invD = 1.0f / std::sqrt(d2);
  return {lx * invD, ly * invD, lz * invD, invD, d2};
}

/// The glossy part of the BRDF: a normalised Blinn-Phong lobe of exponent e and the
/// given weight at n·h = nh, with Schlick's rational form nh / (e - e·nh + nh) in place
/// of nh^e (the same lobe within a few percent, without pow()). Inline so that the lane
/// loops that call it vectorise.
inline float specularLobe(float weight, float e, float nh) {
  return weight * (e + 8) * (0.125f * 0.318309886183790671f) * (nh / std::max(e - e * nh + nh, 1e-30f));
}

}  // namespace spindle
