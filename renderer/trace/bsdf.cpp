#include "trace/bsdf.h"

#include <algorithm>

namespace spindle {

Material makeMaterial(const MaterialDesc& desc) {
  Material m;
  m.albedo = glm::vec3(desc.color);
  m.specular = static_cast<float>(desc.specular);
  // Roughness 0..1 → Blinn-Phong exponent, the usual 2/α² - 2 with α = roughness².
  const float alpha = std::max(0.02f, static_cast<float>(desc.roughness * desc.roughness));
  m.exponent = std::min(2.0f / (alpha * alpha) - 2.0f, 10000.0f);
  m.reflectivity = static_cast<float>(desc.reflectivity);
  m.emission = glm::vec3(desc.emission);
  return m;
}

}  // namespace spindle
