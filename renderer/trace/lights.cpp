#include "trace/lights.h"

#include <cmath>

namespace spindle {

namespace {
glm::vec3 toFloat(const glm::dvec3& v) { return glm::vec3(v); }
}  // namespace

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
    l.area = 4 * kPiF * l.radius * l.radius;
    l.radiance = l.power / (kPiF * l.radius * l.radius);
  }
  return l;
}

}  // namespace spindle
