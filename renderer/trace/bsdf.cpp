#include "trace/bsdf.h"

#include <algorithm>

namespace spindle {

namespace {

float toF(double v) { return static_cast<float>(v); }

}  // namespace

Material makeMaterial(const MaterialDesc& d) {
  Material m;
  m.baseAlbedo = glm::vec3(d.baseWeight * d.baseColor);
  m.metalness = toF(d.baseMetalness), m.diffuseRoughness = toF(d.baseDiffuseRoughness);
  m.specularWeight = toF(d.specularWeight), m.specularColor = glm::vec3(d.specularColor);
  m.specularRoughness = toF(d.specularRoughness), m.ior = toF(d.specularIor);
  m.transmissionWeight = toF(d.transmissionWeight), m.transmissionColor = glm::vec3(d.transmissionColor);
  m.transmissionDepth = toF(d.transmissionDepth);
  m.coatWeight = toF(d.coatWeight), m.coatColor = glm::vec3(d.coatColor);
  m.coatRoughness = toF(d.coatRoughness), m.coatIor = toF(d.coatIor);
  m.emission = glm::vec3(d.emission());
  m.thinWalled = d.thinWalled;
  // OpenPBR's α = roughness².
  m.specularAlpha = m.specularRoughness * m.specularRoughness, m.coatAlpha = m.coatRoughness * m.coatRoughness;
  m.roughSpecular = m.specularAlpha >= kernel_baseline::kSmoothAlpha, m.roughCoat = m.coatAlpha >= kernel_baseline::kSmoothAlpha;
  for (int k = 0; k < 3; ++k) m.conductorB[k] = kernel_baseline::conductorB(m.baseAlbedo[k], m.specularColor[k]);
  // The lobes' albedo curves at this roughness and index (the tables' nodes of cos θo).
  using namespace kernel_baseline;
  for (int i = 0; i < kTableMu; ++i) {
    const float mu = static_cast<float>(i) / (kTableMu - 1);
    for (int side = 0; side < 2; ++side) {
      const float rt = dielectricTable(kDielectricAlbedo, side, mu, m.specularRoughness, m.ior);
      const float r = dielectricTable(kDielectricReflectance, side, mu, m.specularRoughness, m.ior);
      m.specularComp[side][i] = 1 / rt, m.specularReflect[side][i] = r / rt;
    }
    const float rt = dielectricTable(kDielectricAlbedo, 0, mu, m.coatRoughness, m.coatIor);
    m.coatComp[i] = 1 / rt, m.coatReflect[i] = dielectricTable(kDielectricReflectance, 0, mu, m.coatRoughness, m.coatIor) / rt;
    m.conductorE[i] = conductorAlbedo(mu, m.specularRoughness);
    m.diffuseE[i] = diffuseAlbedo(mu, m.diffuseRoughness);
  }
  m.diffuseMeanE = diffuseMeanAlbedo(m.diffuseRoughness);
  const bool baseShows = m.metalness < 1;
  m.metal = m.metalness > 0 && m.specularWeight > 0;
  m.specular = baseShows && m.specularWeight > 0;
  m.transmission = baseShows && m.transmissionWeight > 0;
  m.diffuse = baseShows && m.transmissionWeight < 1 && (m.baseAlbedo.x > 0 || m.baseAlbedo.y > 0 || m.baseAlbedo.z > 0);
  m.coat = m.coatWeight > 0;
  return m;
}

}  // namespace spindle
