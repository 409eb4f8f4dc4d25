#include "trace/shading.h"

#include <cmath>

namespace spindle {

namespace {
constexpr float kPi = 3.14159265358979f;
glm::vec3 toFloat(const glm::dvec3& v) { return glm::vec3(v); }
}  // namespace

Material makeMaterial(const MaterialDesc& desc) {
  Material m;
  m.albedo = toFloat(desc.color);
  m.specular = static_cast<float>(desc.specular);
  // Roughness 0..1 → Blinn-Phong exponent, the usual 2/α² - 2 with α = roughness².
  const float alpha = std::max(0.02f, static_cast<float>(desc.roughness * desc.roughness));
  m.exponent = std::min(2.0f / (alpha * alpha) - 2.0f, 10000.0f);
  m.reflectivity = static_cast<float>(desc.reflectivity);
  m.emission = toFloat(desc.emission);
  return m;
}

Light makeLight(const LightDesc& desc) {
  Light l;
  l.type = desc.type;
  l.shape = desc.shape;
  l.position = toFloat(desc.position);
  l.direction = glm::normalize(toFloat(desc.direction));
  l.power = toFloat(desc.color * desc.intensity);
  l.radius = static_cast<float>(desc.radius);
  l.samples = desc.type == LightType::Area ? desc.samples : 1;
  if (desc.type == LightType::Area && desc.shape == AreaShape::Rectangle) {
    const glm::vec3 n = l.direction;
    const glm::vec3 helper = std::abs(n.z) < 0.9f ? glm::vec3(0, 0, 1) : glm::vec3(1, 0, 0);
    const glm::vec3 u = glm::normalize(glm::cross(helper, n));
    const glm::vec3 v = glm::cross(n, u);
    l.edgeU = u * static_cast<float>(desc.size.x);
    l.edgeV = v * static_cast<float>(desc.size.y);
    l.area = static_cast<float>(desc.size.x * desc.size.y);
    l.radiance = l.power / l.area;
  }
  if (desc.type == LightType::Area && desc.shape == AreaShape::Sphere) {
    l.area = 4 * kPi * l.radius * l.radius;
    l.radiance = l.power / (kPi * l.radius * l.radius);
  }
  return l;
}

LightSample sampleLight(const Light& light, const glm::vec3& p, float u1, float u2) {
  LightSample s;
  switch (light.type) {
    case LightType::Directional:
      s.wi = -light.direction;
      s.distance = std::numeric_limits<float>::infinity();
      s.irradiance = light.power;
      return s;
    case LightType::Point: {
      const PointLightGeometry g = pointLightGeometry(light.position, p.x, p.y, p.z);
      s.wi = glm::vec3(g.wix, g.wiy, g.wiz);
      s.distance = g.d2 * g.invD;
      s.irradiance = light.power * (g.invD * g.invD);  // intensity / r²
      return s;
    }
    case LightType::Area:
      break;
  }
  if (light.shape == AreaShape::Rectangle) {
    // Uniform point on the rectangle; one-sided, facing `direction`. `power` is the
    // on-axis intensity, so the radiance is power / area: E = power cosθl / d².
    const glm::vec3 q = light.position + (u1 - 0.5f) * light.edgeU + (u2 - 0.5f) * light.edgeV;
    const glm::vec3 d = q - p;
    const float d2 = glm::dot(d, d);
    s.distance = std::sqrt(d2);
    s.wi = d / s.distance;
    const float cosLight = glm::dot(light.direction, -s.wi);
    s.irradiance = cosLight > 0 ? light.power * (cosLight / d2) : glm::vec3(0);
    return s;
  }
  // Sphere: sample the cone it subtends uniformly in solid angle. Radiance
  // power / (π R²) over the cone's solid angle 2π(1 - cosθmax).
  const glm::vec3 toCentre = light.position - p;
  const float dc = glm::length(toCentre);
  const glm::vec3 w = toCentre / dc;
  if (dc <= light.radius * 1.0001f) {
    s.wi = w;
    s.distance = 0;
    return s;  // inside the light: no defined direction, no contribution
  }
  const float sinMax2 = (light.radius * light.radius) / (dc * dc);
  const float cosMax = std::sqrt(std::max(0.0f, 1 - sinMax2));
  const float cosT = 1 - u1 * (1 - cosMax);
  const float sinT = std::sqrt(std::max(0.0f, 1 - cosT * cosT));
  const float phi = 2 * kPi * u2;
  const glm::vec3 helper = std::abs(w.z) < 0.9f ? glm::vec3(0, 0, 1) : glm::vec3(1, 0, 0);
  const glm::vec3 a = glm::normalize(glm::cross(helper, w));
  const glm::vec3 b = glm::cross(w, a);
  s.wi = glm::normalize(sinT * std::cos(phi) * a + sinT * std::sin(phi) * b + cosT * w);
  // Distance to the sphere's near surface along wi.
  const float proj = glm::dot(toCentre, s.wi);
  const float disc = std::max(0.0f, proj * proj - (dc * dc - light.radius * light.radius));
  s.distance = proj - std::sqrt(disc);
  s.irradiance = light.power * (2 * kPi * (1 - cosMax) / (kPi * light.radius * light.radius));
  return s;
}

}  // namespace spindle
