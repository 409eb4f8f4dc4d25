#include "trace/bsdf.h"

#include <algorithm>
#include <cmath>

namespace spindle {

namespace {

float toF(double v) { return static_cast<float>(v); }

}  // namespace

Material makeMaterial(const MaterialDesc& d) {
  Material m;
  m.baseAlbedo = glm::vec3(d.baseWeight * d.baseColor);
  m.baseWeight = toF(d.baseWeight), m.baseColor = glm::vec3(d.baseColor);
  m.textured = !d.textures.empty();
  for (const MaterialTexture& t : d.textures) {
    m.texturedSpecularRoughness |= t.param == MaterialParam::SpecularRoughness;
    m.texturedCoatRoughness |= t.param == MaterialParam::CoatRoughness;
  }
  m.surfaceMapped = d.normalMap || d.bumpMap;
  m.metalness = toF(d.baseMetalness), m.diffuseRoughness = toF(d.baseDiffuseRoughness);
  m.specularWeight = toF(d.specularWeight), m.specularColor = glm::vec3(d.specularColor);
  m.specularRoughness = toF(d.specularRoughness), m.ior = toF(d.specularIor);
  m.transmissionWeight = toF(d.transmissionWeight), m.transmissionColor = glm::vec3(d.transmissionColor);
  m.transmissionDepth = toF(d.transmissionDepth);
  m.coatWeight = toF(d.coatWeight), m.coatColor = glm::vec3(d.coatColor);
  m.coatRoughness = toF(d.coatRoughness), m.coatIor = toF(d.coatIor);
  m.emission = glm::vec3(d.emission());
  m.thinWalled = d.thinWalled;
  m.opacity = toF(d.geometryOpacity);
  m.emission *= m.opacity;  // (a cut-out emits where it is)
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
  m.coat = m.coatWeight > 0;
  const float f0 = kernel_baseline::fresnelDielectric(1, m.ior).F, f0Coat = kernel_baseline::fresnelDielectric(1, m.coatIor).F;
  const float through = (1 - m.metalness) * m.transmissionWeight * (1 - m.coatWeight * f0Coat);
  const float cut = 1 - m.opacity;
  for (int k = 0; k < 3; ++k) {
    m.shadowSolid[k] = cut + m.opacity * through * (1 - m.specularWeight * f0) * std::sqrt(m.transmissionColor[k]);
    m.shadowSheet[k] = cut + m.opacity * through * (1 - m.specularWeight * kernel_baseline::thinSheetReflectance(f0)) * m.transmissionColor[k];
  }
  m.shadowCutout = cut;
  return m;
}

MaterialTable makeMaterialTable(const std::vector<Material>& materials) {
  MaterialTable t;
  const int n = t.count = static_cast<int>(materials.size());
  t.constants.assign(static_cast<size_t>(MaterialTable::kConstants * n), 0.0f);
  for (int i = 0; i < n; ++i) {
    const Material& m = materials[static_cast<size_t>(i)];
    // The constants, in MaterialLane's order.
    MaterialLane lane{};
    for (int k = 0; k < 3; ++k) {
      lane.base[k] = m.baseAlbedo[k], lane.specularColor[k] = m.specularColor[k], lane.transmissionColor[k] = m.transmissionColor[k];
      lane.coatColor[k] = m.coatColor[k], lane.conductorB[k] = m.conductorB[k];
    }
    lane.specularWeight = m.specularWeight, lane.metalness = m.metalness, lane.transmissionWeight = m.transmissionWeight;
    lane.coatWeight = m.coatWeight, lane.ior = m.ior, lane.coatIor = m.coatIor, lane.specularAlpha = m.specularAlpha;
    lane.coatAlpha = m.coatAlpha, lane.diffuseRoughness = m.diffuseRoughness, lane.diffuseMeanE = m.diffuseMeanE;
    lane.transmissionDepth = m.transmissionDepth, lane.roughSpecular = m.roughSpecular, lane.roughCoat = m.roughCoat;
    lane.thinWalled = m.thinWalled, lane.opacity = m.opacity;
    const float* c = &lane.base[0];
    for (int k = 0; k < MaterialTable::kConstants; ++k) t.constants[static_cast<size_t>(k * n + i)] = c[k];
    t.lanes.push_back(lane);
    // The curves, in MaterialTable::Curve's order.
    const float* curves[MaterialTable::kCurves] = {m.specularReflect[0], m.specularReflect[1], m.specularComp[0], m.specularComp[1],
                                                   m.coatReflect, m.coatComp, m.conductorE, m.diffuseE};
    for (const float* curve : curves) t.curves.insert(t.curves.end(), curve, curve + kTableMu);
    const bool reflects = m.specular || m.metal;
    std::int32_t bits = kLobeDiffuse;
    if (m.specular && m.roughSpecular) bits |= kLobeSpecular;
    if (m.metal && m.roughSpecular) bits |= kLobeMetal;
    if (m.coat && m.roughCoat) bits |= kLobeCoat;
    if (m.transmission && m.roughSpecular) bits |= kLobeTransmission;
    if (m.diffuseRoughness > 0) bits |= kLobeRoughDiffuse;
    if ((reflects && !m.roughSpecular) || m.transmission || (m.coat && !m.roughCoat) || m.opacity < 1) bits |= MaterialTable::kMaterialDelta;
    if (m.opacity < 1) bits |= MaterialTable::kMaterialCutout;
    if (m.transmission && m.transmissionDepth > 0) bits |= MaterialTable::kMaterialAbsorbs;
    if (m.thinWalled) bits |= MaterialTable::kMaterialThin;
    if (!m.specular && !m.metal && !m.transmission && !m.coat && m.diffuseRoughness == 0 && m.opacity == 1)
      bits |= MaterialTable::kMaterialLambert;
    // A textured material's constants are its textures' means (materialAtMeans), so its
    // lobes are those above; a roughness map may make them sharp or rough lane by lane.
    if (m.textured) {
      bits = (bits | MaterialTable::kMaterialTextured) & ~MaterialTable::kMaterialLambert;
      if (m.texturedSpecularRoughness) {
        bits |= MaterialTable::kMaterialDelta;
        if (m.specular) bits |= kLobeSpecular;
        if (m.metal) bits |= kLobeMetal;
        if (m.transmission) bits |= kLobeTransmission;
      }
      if (m.texturedCoatRoughness && m.coat) bits |= MaterialTable::kMaterialDelta | kLobeCoat;
    }
    if (m.surfaceMapped) bits = (bits | MaterialTable::kMaterialSurfaceMap) & ~MaterialTable::kMaterialLambert;
    t.bits.push_back(bits);
  }
  return t;
}

}  // namespace spindle
