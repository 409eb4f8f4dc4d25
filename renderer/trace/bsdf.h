#pragma once
// The materials: OpenPBR Surface's parameters in render-ready form (made once per
// Renderer), and the one definition of the BSDF, its value, its density and its sampling,
// for both integrators and for the scalar reference of the tests.
//
// The layers, top to bottom, as OpenPBR stacks them (albedo scaling: a layer passes on
// what it does not reflect, 1 - E(μo) of it, E its directional albedo at the viewer):
//   coat (a GGX dielectric of coat_ior, weight coat_weight; below it coat_color tints)
//   → a mix by base_metalness of a GGX conductor (F82-tint Fresnel: base_color at normal
//     incidence, specular_color at 82°) and the dielectric base:
//     GGX reflection of specular_ior (× specular_weight, specular_color) over a mix by
//     transmission_weight of GGX transmission (Walter et al.) and the diffuse base
//     (base_weight · base_color; Fujii's Oren-Nayar with EON's multiple-scattering term
//     when base_diffuse_roughness > 0, else Lambert).
// Each rough microfacet lobe is divided by its single-scattering albedo at μo (Turquin's
// energy compensation; for a conductor 1 + F0 (1 - E) / E), from the build-time tables
// (microfacet_tables.h), so a white conductor and a clear dielectric return all the light
// they receive at every roughness. Below kSmoothAlpha a lobe is a delta lobe: the direct
// integrator traces it (mirror and refraction chains), the path integrator samples it.
//
// A lane's closure (SurfaceLane) is fixed where the ray hits (surface_decode.cpp,
// setupClosure): the layers' weights at μo, folded into each lobe's weight.
#include <cstdint>
#include <type_traits>
#include <vector>

#include <glm/glm.hpp>

#include "trace/lane_math.h"
#include "trace/microfacet.h"
#include "trace/microfacet_tables.h"
#include "spindle/scene/scene.h"

namespace spindle {

/// The lobes, as bits: which of them a packet's materials have, so a lane loop can leave
/// out the others (the same bits where their weight is 0).
enum LobeBits : unsigned {
  kLobeDiffuse = 1,
  kLobeSpecular = 2,      // dielectric reflection
  kLobeTransmission = 4,
  kLobeRoughDiffuse = 8,  // Oren-Nayar rather than Lambert
  kLobeMetal = 16,
  kLobeCoat = 32,
  kClassicLobes = kLobeDiffuse | kLobeSpecular,
  kAllLobes = 63,
};

/// setupClosure's part beyond the lobes: every lane's dielectric interface is rough and
/// not a sheet (its albedo and compensation from the tables).
inline constexpr unsigned kClosureTabled = 1u << 8;

/// A material, render-ready: OpenPBR's parameters, with what they give fixed per
/// material: the albedo curves over cos θo of its lobes (at its roughness and index).
struct Material {
  glm::vec3 baseAlbedo{0.8f};  // base_weight · base_color: the albedo pass, the diffuse colour, a conductor's F0
  float baseWeight = 1;        // ... its factors (a texture may replace one)
  glm::vec3 baseColor{0.8f};
  bool textured = false;       // a parameter has a texture (material_maps.h): the lanes look it up
  bool texturedSpecularRoughness = false, texturedCoatRoughness = false;  // ... sharp in some lanes, rough in others
  bool surfaceMapped = false;  // a normal or bump map
  float metalness = 0, diffuseRoughness = 0;
  float specularWeight = 1;
  glm::vec3 specularColor{1};
  float specularRoughness = 0.3f, ior = 1.5f;
  float transmissionWeight = 0;
  glm::vec3 transmissionColor{1};
  float transmissionDepth = 0;
  float coatWeight = 0;
  glm::vec3 coatColor{1};
  float coatRoughness = 0, coatIor = 1.6f;
  glm::vec3 emission{0};  // emission_luminance · emission_color · geometry_opacity
  bool thinWalled = false;
  float opacity = 1;      // geometry_opacity: the surface is there with this chance
  /// Derived: α (roughness²) of the specular and coat lobes; the conductor's F82 term
  /// (conductorB); per cos θo node (kTableMu), each side (0 outside, 1 inside): the
  /// specular reflection's albedo and its compensation 1 / E (dielectric), the coat's,
  /// the conductor's compensation for a Fresnel factor of 1, the diffuse lobe's albedo.
  float specularAlpha = 0.09f, coatAlpha = 0;
  glm::vec3 conductorB{0};
  float specularReflect[2][kTableMu], specularComp[2][kTableMu];
  float coatReflect[kTableMu], coatComp[kTableMu];
  float conductorE[kTableMu], diffuseE[kTableMu];
  float diffuseMeanE = 1;
  /// Which lobes it has at all, and which of them are rough (non-delta).
  bool specular = true, transmission = false, metal = false, coat = false;
  bool roughSpecular = true, roughCoat = false;
  /// What a shadow ray of the direct integrator keeps crossing this surface: where it is
  /// not (1 - opacity), and its transmission at normal incidence where it is (1 - F0 of
  /// each interface), on a solid's surface (transmission_color's square root: a solid is
  /// crossed twice) and on a sheet; the path integrator's: where it is not.
  glm::vec3 shadowSolid{0}, shadowSheet{0};
  float shadowCutout = 0;
};

Material makeMaterial(const MaterialDesc& desc);

/// The materials as the decoder gathers them, lane by lane by material index: each
/// material's constants (MaterialLane's, in its order) and albedo curves over cos θo, and
/// its flags (the LobeBits it has, and kMaterial* below).
struct MaterialTable {
  enum Curve { kSpecularReflect, kSpecularReflectInside, kSpecularComp, kSpecularCompInside, kCoatReflect, kCoatComp, kConductorE,
               kDiffuseE, kCurves };
  static constexpr int kStride = kCurves * kTableMu;  // one material's curves
  static constexpr int kConstants = 30;               // MaterialLane's constants
  // kMaterialDelta: a delta lobe, or a transmission (the direct integrator's chains follow both).
  static constexpr std::int32_t kMaterialDelta = 1 << 8, kMaterialAbsorbs = 1 << 9, kMaterialThin = 1 << 10;
  /// Lambert's lobe alone: its closure is its base albedo, at every angle (lambertClosure).
  static constexpr std::int32_t kMaterialLambert = 1 << 11;
  /// geometry_opacity under 1: shadow rays pass it, rays go through it.
  static constexpr std::int32_t kMaterialCutout = 1 << 12;
  /// A parameter from a texture (its lanes' closures from their lookups); a normal or bump map.
  static constexpr std::int32_t kMaterialTextured = 1 << 13, kMaterialSurfaceMap = 1 << 14;
  std::vector<float> curves, constants;  // constants[c * count + material]
  std::vector<struct MaterialLane> lanes;  // the same constants per material, whole (its curves' fields 0)
  std::vector<std::int32_t> bits;
  int count = 0;
};
MaterialTable makeMaterialTable(const std::vector<Material>& materials);

/// One lane's material as its closure reads it: the material's constants (the order of
/// MaterialTable::constants), and its albedo curves at the lane's cos θo and side.
struct MaterialLane {
  float base[3], specularColor[3], transmissionColor[3], coatColor[3], conductorB[3];
  float specularWeight, metalness, transmissionWeight, coatWeight, ior, coatIor, specularAlpha, coatAlpha;
  float diffuseRoughness, diffuseMeanE, transmissionDepth, roughSpecular, roughCoat, thinWalled, opacity;
  // (at cos θo)
  float eSpecular, compSpecular, eCoat, compCoat, eConductor, eDiffuse;
};
static_assert(sizeof(MaterialLane) / sizeof(float) == MaterialTable::kConstants + 6, "MaterialTable::kConstants counts MaterialLane's constants");


}  // namespace spindle

namespace spindle::SPINDLE_KERNEL_NS {

/// One lane's surface as the BSDF sees it: the shading and geometric normals and the
/// direction to the viewer (unit vectors, the normals on the viewer's side), and the
/// closure there: each lobe's weight with the layers above it applied at μo (and, for
/// a rough lobe, its energy compensation), the chance that sampling picks each lobe.
struct SurfaceLane {
  V3 n, ng, wo;
  float kd[3], sigma;        // diffuse: weight, Oren-Nayar roughness (0: Lambert)
  float dE0, dMean;          // ... EON: the white lobe's albedo at μo, and its mean
  float ks[3];               // dielectric reflection
  float kt[3];               // transmission
  float km[3], f0[3], fb[3]; // conductor: weight, F82-tint's F0 and term
  float kc;                  // coat reflection
  float alpha, eta;          // specular: α, relative index of the far side (1 / ior leaving a solid)
  float alphaC, etaC;        // coat
  float pd, ps, pm, pp;      // the chance for sampling of the diffuse lobe, the dielectric interface (its
                             // reflection and transmission, then one by reflectChance), the conductor, the
                             // cut-out's way through; the coat's: the rest
  float pass;                // a cut-out (geometry_opacity o < 1): 1 - o goes straight through
  std::int32_t thin;         // a thin sheet: no refraction, both faces alike
};

/// The closure of a material seen at cos θo = co from inside its solid or not, on a sheet
/// (`thin`: an open surface, or geometry_thin_walled): every weight but the geometry,
/// which the caller sets; and `rough`, the albedo per channel of its non-delta lobes at
/// μo: what light arriving evenly from all directions (`ambient`) gives back, and the
/// path integrator's estimate of the sky (the delta lobes' share is the direct
/// integrator's chains'). transmission_color tints at the surface of a sheet, and where a
/// solid of transmission_depth 0 is entered. Straight-line arithmetic with selects, so
/// that the decoder's lane loop vectorises.
template <unsigned kParts = kAllLobes>
SPINDLE_LANE SurfaceLane setupClosure(const MaterialLane& m, float co, bool inside, bool thin, float rough[3]) {
  // (kParts: the parts the material has, kLobeCoat, kLobeMetal, kLobeTransmission; a part
  // left out is one whose weight is 0, and gives the same bits as its arithmetic would.)
  constexpr bool kCoat = (kParts & kLobeCoat) != 0, kMetal = (kParts & kLobeMetal) != 0, kThrough = (kParts & kLobeTransmission) != 0;
  constexpr bool kTabled = (kParts & kClosureTabled) != 0;
  SurfaceLane s;
  const bool roughS = m.roughSpecular != 0, roughC = m.roughCoat != 0;
  // Coat (on the outside only): its reflection's albedo here, what it lets through tinted.
  float under[3] = {1, 1, 1}, aC = 0;
  s.kc = 0;
  if constexpr (kCoat) {
    const float cw = selectF(inside, 0.0f, m.coatWeight);
    const float eCoat = selectF(roughC, m.eCoat, fresnelDielectric(co, m.coatIor).F);
    for (int k = 0; k < 3; ++k) under[k] = (1 - cw) + cw * m.coatColor[k] * (1 - eCoat);
    s.kc = cw * selectF(roughC, m.compCoat, 1.0f);
    aC = cw * eCoat;
  }
  // The dielectric interface: its reflection's albedo here and its compensation. (A
  // sheet's reflection and transmission share the reflection's geometry: together they
  // keep what a Fresnel factor of 1 keeps, the conductor's curve.)
  const float eta = selectF(inside, 1 / m.ior, m.ior);
  // (kTabled: the caller knows every lane's interface is rough and no sheet, so the
  // exact Fresnel factor would be computed for nothing.)
  const bool tabled = kTabled || (roughS & !thin);
  float fSmooth = 0;
  if constexpr (!kTabled) {
    const float F = fresnelDielectric(co, eta).F;
    fSmooth = selectF(thin, thinSheetReflectance(F), F);
  }
  const float eSpec = selectF(tabled, m.eSpecular, fSmooth);
  const float specComp = selectF(tabled, m.compSpecular, selectF(roughS, 1 / m.eConductor, 1.0f));
  const float below = 1 - m.specularWeight * eSpec;
  const float base = 1 - m.metalness;
  const bool tintIn = thin | (!inside & !(m.transmissionDepth > 0));
  float aD = 0, aI = 0, aM = 0;
  for (int k = 0; k < 3; ++k) {
    const float f0 = m.base[k];
    s.f0[k] = f0, s.fb[k] = m.conductorB[k];
    // The conductor: Turquin's compensation 1 + F0 (1 - E) / E, its albedo by F(μo).
    float aMk = 0;
    s.km[k] = 0;
    if constexpr (kMetal) {
      const float w = under[k] * m.metalness * m.specularWeight;
      s.km[k] = w * selectF(roughS, 1 + f0 * (1 - m.eConductor) / m.eConductor, 1.0f);
      aMk = w * conductorFresnel(co, f0, m.conductorB[k]);
    }
    const float ks = under[k] * base * m.specularWeight * m.specularColor[k];
    float kt = 0;
    if constexpr (kThrough) kt = under[k] * base * m.transmissionWeight * selectF(tintIn, m.transmissionColor[k], 1.0f);
    s.ks[k] = ks * specComp, s.kt[k] = kt * specComp;
    s.kd[k] = under[k] * base * (1 - m.transmissionWeight) * f0 * below;
    const float interface = ks * eSpec + kt * (1 - eSpec);
    aD += s.kd[k], aI += interface, aM += aMk;
    rough[k] = s.kd[k] + selectF(roughS, interface + aMk, 0.0f) + selectF(roughC, aC, 0.0f);
  }
  s.sigma = m.diffuseRoughness, s.dE0 = m.eDiffuse, s.dMean = m.diffuseMeanE;
  s.alpha = m.specularAlpha, s.eta = eta, s.alphaC = m.coatAlpha, s.etaC = m.coatIor;
  s.thin = thin;
  // A cut-out: the surface is there with chance o, else the light goes straight through.
  const float o = m.opacity;
  for (int k = 0; k < 3; ++k) s.kd[k] *= o, s.ks[k] *= o, s.kt[k] *= o, s.km[k] *= o, rough[k] *= o;
  s.kc *= o, s.pass = 1 - o;
  // Lobes by their albedo here, each that has one at least a tenth of its share (so a
  // lobe that is dim at μo but bright towards some wi is not a firefly); a black lobe is
  // never picked.
  const float aC3 = 3 * aC * o, aP = 3 * s.pass;  // (the others are sums of 3 channels)
  aD *= o, aI *= o, aM *= o;
  const float total = aD + aI + aM + aC3 + aP;
  const float some = static_cast<float>(aD > 0) + static_cast<float>(aI > 0) + static_cast<float>(aM > 0) + static_cast<float>(aC3 > 0) +
                     static_cast<float>(aP > 0);
  const float invTotal = 0.9f / total, floor = 0.1f / some;
  s.pd = selectF(aD > 0, aD * invTotal + floor, 0.0f), s.ps = selectF(aI > 0, aI * invTotal + floor, 0.0f);
  s.pm = selectF(aM > 0, aM * invTotal + floor, 0.0f), s.pp = selectF(aP > 0, aP * invTotal + floor, 0.0f);
  s.pd = selectF(total > 0, s.pd, 1.0f);
  return s;
}

/// setupClosure of a material with Lambert's lobe alone (MaterialTable::kMaterialLambert:
/// no specular weight, conductor, transmission, coat or diffuse roughness): the base
/// albedo, picked always. (setupClosure gives the same weights; its chances may differ
/// in the last bit.)
SPINDLE_LANE SurfaceLane lambertClosure(const MaterialLane& m, float rough[3]) {
  SurfaceLane s;
  for (int k = 0; k < 3; ++k) {
    s.kd[k] = rough[k] = s.f0[k] = m.base[k], s.fb[k] = m.conductorB[k];
    s.ks[k] = s.kt[k] = s.km[k] = 0;
  }
  s.kc = 0, s.sigma = 0, s.dE0 = 1, s.dMean = m.diffuseMeanE;
  s.alpha = m.specularAlpha, s.eta = m.ior, s.alphaC = m.coatAlpha, s.etaC = m.coatIor;
  s.pd = 1, s.ps = s.pm = s.pp = 0, s.pass = 0;
  s.thin = 0;
  return s;
}

/// The value of curve `c` of a material's curves (MaterialTable::curves' layout) at a
/// position on the cos θo axis.
SPINDLE_LANE float curveAt(const float* curves, int c, TableCoord at) {
  const float* t = curves + c * kTableMu;
  return t[at.i] + at.f * (t[at.i + 1] - t[at.i]);
}

/// The MaterialLane of material `index` of a table at cos θo = co (scalar: the tests'
/// reference, and the decoder's packets of more than one material).
SPINDLE_LANE MaterialLane materialLane(const MaterialTable& t, int index, float co, bool inside) {
  MaterialLane m;
  float* c = &m.base[0];
  for (int k = 0; k < MaterialTable::kConstants; ++k) c[k] = t.constants[static_cast<size_t>(k * t.count + index)];
  const float* curves = t.curves.data() + static_cast<size_t>(index) * MaterialTable::kStride;
  const TableCoord at = tableCoord(co, kTableMu);
  const int side = inside ? 1 : 0;  // (each inside curve follows its outside one)
  m.eSpecular = curveAt(curves, MaterialTable::kSpecularReflect + side, at);
  m.compSpecular = curveAt(curves, MaterialTable::kSpecularComp + side, at);
  m.eCoat = curveAt(curves, MaterialTable::kCoatReflect, at), m.compCoat = curveAt(curves, MaterialTable::kCoatComp, at);
  m.eConductor = curveAt(curves, MaterialTable::kConductorE, at), m.eDiffuse = curveAt(curves, MaterialTable::kDiffuseE, at);
  return m;
}

/// The chance that the dielectric interface reflects at a facet of Fresnel factor F
/// (else it transmits): its two weights there, as sampling pbrt's dielectric does.
SPINDLE_LANE float reflectChance(const SurfaceLane& s, float F) {
  const float r = (s.ks[0] + s.ks[1] + s.ks[2]) * F, t = (s.kt[0] + s.kt[1] + s.kt[2]) * (1 - F);
  return selectF(r + t > 0, r / (r + t), 1.0f);
}

/// The BSDF towards wi: f·cosθi of the non-delta lobes, and the density with which
/// sampleBsdf picks wi (solid angle; the delta lobes' shares never pick it). Zero on the
/// wrong side of the shading or geometric surface. kLobes leaves out lobes no lane has.
struct BsdfValue {
  float fcos[3], pdf;
};
template <unsigned kLobes = kAllLobes>
SPINDLE_LANE BsdfValue evalBsdf(const SurfaceLane& s, V3 wi) {
  const float co = std::max(dot(s.n, s.wo), 1e-6f), ci = dot(s.n, wi), gi = dot(s.ng, wi);
  const bool above = (ci > 0) & (gi > 0), beneath = (ci < 0) & (gi < 0);
  BsdfValue v{{0, 0, 0}, 0};
  // Diffuse: Lambert, or Fujii's Oren-Nayar plus EON's multiple scattering.
  float dfac = kInvPiF, dms = 0;
  if constexpr ((kLobes & kLobeRoughDiffuse) != 0) {
    const float sg = s.sigma, A = 1 / (1 + (0.5f - 2 / (3 * kPiF)) * sg);
    const float sv = dot(wi, s.wo) - ci * co, t = selectF(sv > 0, std::max(ci, co), 1.0f);
    const float fon = kInvPiF * A * (1 + sg * sv / t);
    const float eI = diffuseAlbedo(ci, sg);
    dms = selectF(sg > 0, kInvPiF * (1 - s.dE0) * (1 - eI) / (1 - s.dMean), 0.0f);
    dfac = selectF(sg > 0, fon, kInvPiF);
  }
  const float pdfD = ci * kInvPiF;
  float pdf = 0;
  for (int k = 0; k < 3; ++k) {
    const float rho = s.kd[k];
    float f = dfac;
    if constexpr ((kLobes & kLobeRoughDiffuse) != 0) f += rho * (s.dMean / (1 - rho * (1 - s.dMean))) * dms;  // EON's ρ_ms / ρ
    v.fcos[k] = selectF(above, rho * f * ci, 0.0f);
  }
  pdf = selectF(above, s.pd * pdfD, 0.0f);
  if constexpr ((kLobes & (kLobeSpecular | kLobeMetal | kLobeCoat)) != 0) {
    // Reflection lobes share the half vector.
    const V3 h = normalized(s.wo + wi);
    const float nh = dot(s.n, h), oh = dot(s.wo, h), ciA = std::max(ci, 1e-6f), ohC = std::min(oh, 1.0f);
    const bool ok = above & (oh > 0);
    float lobes[3] = {0, 0, 0}, lobePdf = 0;
    if constexpr ((kLobes & (kLobeSpecular | kLobeMetal)) != 0) {
      const float a2 = s.alpha * s.alpha, D = ggxD(nh, a2);
      const float DG = D * smithG2(co, ciA, a2) / (4 * co), pdfR = smithG1(co, a2) * D / (4 * co);
      const bool rough = s.alpha >= kSmoothAlpha;
      float F = 0, chance = 0;
      if constexpr ((kLobes & kLobeSpecular) != 0) {
        const float fr = fresnelDielectric(ohC, s.eta).F;
        F = selectF(s.thin != 0, thinSheetReflectance(fr), fr);
        chance = s.ps * reflectChance(s, F);
      }
      for (int k = 0; k < 3; ++k) {
        float f = s.ks[k] * F;
        if constexpr ((kLobes & kLobeMetal) != 0) f += s.km[k] * conductorFresnel(ohC, s.f0[k], s.fb[k]);
        lobes[k] = selectF(rough, f * DG, 0.0f);
      }
      lobePdf = selectF(rough, (chance + s.pm) * pdfR, 0.0f);
    }
    if constexpr ((kLobes & kLobeCoat) != 0) {
      const float c2 = s.alphaC * s.alphaC, D = ggxD(nh, c2);
      const bool roughC = s.alphaC >= kSmoothAlpha;
      const float coat = s.kc * fresnelDielectric(ohC, s.etaC).F * D * smithG2(co, ciA, c2) / (4 * co);
      const float pc = std::max(0.0f, 1 - s.pd - s.ps - s.pm - s.pp);
      for (int k = 0; k < 3; ++k) lobes[k] += selectF(roughC, coat, 0.0f);
      lobePdf += selectF(roughC, pc * smithG1(co, c2) * D / (4 * co), 0.0f);
    }
    for (int k = 0; k < 3; ++k) v.fcos[k] += selectF(ok, lobes[k], 0.0f);
    pdf += selectF(ok, lobePdf, 0.0f);
  }
  if constexpr ((kLobes & kLobeTransmission) != 0) {
    // Solid: the generalised half vector of refraction; a sheet: the reflection lobe
    // mirrored through the surface.
    const bool thin = s.thin != 0;
    const V3 wr = wi - (2 * ci) * s.n;
    const V3 hs = normalized(s.eta * wi + s.wo), hr = normalized(s.wo + wr);
    const float flip = dot(hs, s.n) < 0 ? -1.0f : 1.0f;
    const V3 h{selectF(thin, hr.x, flip * hs.x), selectF(thin, hr.y, flip * hs.y), selectF(thin, hr.z, flip * hs.z)};
    const float nh = dot(s.n, h), oh = dot(s.wo, h), ih = dot(wi, h), ca = std::max(-ci, 1e-6f);
    const float a2 = s.alpha * s.alpha, D = ggxD(nh, a2), g1 = smithG1(co, a2), G = smithG2(co, ca, a2);
    const Fresnel fr = fresnelDielectric(std::min(std::max(oh, 1e-6f), 1.0f), s.eta);
    const float denom = (ih + oh / s.eta) * (ih + oh / s.eta);
    const float solidF = (1 - fr.F) * D * G * std::abs(ih) * oh / (denom * co) / (s.eta * s.eta);
    const float solidPdf = g1 * oh * D / co * std::abs(ih) / denom;
    const float sheetF = (1 - thinSheetReflectance(fr.F)) * D * G / (4 * co), sheetPdf = g1 * D / (4 * co);
    const float through = 1 - reflectChance(s, selectF(thin, thinSheetReflectance(fr.F), fr.F));
    const bool ok = beneath & (s.alpha >= kSmoothAlpha) & (oh > 0) & (thin | (ih < 0)) & (denom > 0);
    for (int k = 0; k < 3; ++k) v.fcos[k] += selectF(ok, s.kt[k] * selectF(thin, sheetF, solidF), 0.0f);
    pdf += selectF(ok, s.ps * through * selectF(thin, sheetPdf, solidPdf), 0.0f);
  }
  v.pdf = pdf;
  return v;
}

/// f(std::integral_constant<unsigned, L>{}) for L the set of lobes evalBsdf and sampleBsdf
/// are compiled for that covers `lobes` (a packet's LobeBits): the dispatch outside a
/// lane loop, whose body then has no branch on it (a branch inside kept loops scalar).
template <class F>
SPINDLE_LANE decltype(auto) withLobes(unsigned lobes, F&& f) {
  if (lobes == kLobeDiffuse) return f(std::integral_constant<unsigned, kLobeDiffuse>{});
  if ((lobes & ~unsigned{kClassicLobes}) == 0) return f(std::integral_constant<unsigned, kClassicLobes>{});
  // (Metals, and metals mixed with dielectrics: without the transmission's and the
  // coat's arithmetic, the costliest of evalBsdf.)
  if ((lobes & ~unsigned{kClassicLobes | kLobeMetal}) == 0) return f(std::integral_constant<unsigned, kClassicLobes | kLobeMetal>{});
  return f(std::integral_constant<unsigned, kAllLobes>{});
}

/// The delta lobes' weights towards the mirror direction (the dielectric's, the
/// conductor's and the coat's reflections) and straight through or refracted (the
/// transmission's, smooth or rough), at the viewer's μo: what the direct integrator's
/// chains carry.
struct SmoothWeights {
  float mirror[3], refract[3], pass;  // (pass: a cut-out's way straight through, towards -wo)
  V3 refracted;
  bool anyMirror, anyRefract;
};
SPINDLE_LANE SmoothWeights smoothWeights(const SurfaceLane& s) {
  const float co = std::min(std::max(dot(s.n, s.wo), 1e-6f), 1.0f);
  const bool smooth = s.alpha < kSmoothAlpha, smoothC = s.alphaC < kSmoothAlpha;
  const Fresnel fr = fresnelDielectric(co, s.eta);
  const float F = selectF(s.thin != 0, thinSheetReflectance(fr.F), fr.F);
  const float Fc = fresnelDielectric(co, s.etaC).F;
  SmoothWeights w;
  const bool thin = s.thin != 0;
  const float tScale = selectF(thin, 1.0f, 1 / (s.eta * s.eta));
  float m = 0, r = 0;
  for (int k = 0; k < 3; ++k) {
    const float fm = conductorFresnel(co, s.f0[k], s.fb[k]);
    w.mirror[k] = selectF(smooth, s.ks[k] * F + s.km[k] * fm, 0.0f) + selectF(smoothC, s.kc * Fc, 0.0f);
    // (A rough transmission too, as if smooth: the direct integrator has no other way to
    // see through it, and frosted glass would be black.)
    w.refract[k] = selectF(F < 1, s.kt[k] * (1 - F) * tScale, 0.0f);
    m += w.mirror[k], r += w.refract[k];
  }
  const V3 thru = -1.0f * s.wo, bent = refractAbout(s.wo, s.n, s.eta, fr.cosT);
  w.refracted = {selectF(thin, thru.x, bent.x), selectF(thin, thru.y, bent.y), selectF(thin, thru.z, bent.z)};
  w.anyMirror = m > 0, w.anyRefract = r > 0;
  w.pass = s.pass;
  return w;
}

/// The mirror direction of the viewer's about the shading normal.
SPINDLE_LANE V3 mirrorDirection(const SurfaceLane& s) {
  const V3 d = -1.0f * s.wo;
  return normalized(d - (2 * dot(d, s.n)) * s.n);
}

/// A direction from the BSDF: a lobe picked by its chance (SurfaceLane::pd...), then a
/// direction from it, from u in [0, 1)³ and the tangent frame around the shading normal;
/// the sample's weight f·cosθ / pdf, its density (0: a delta lobe's), and whether it is
/// one (on the side its lobe scatters to, finite).
struct BsdfSample {
  V3 wi;
  float weight[3];
  float pdf;
  float etaScale;  // η² through a solid's surface (the weight's 1/η² undone), else 1: what Russian roulette judges by
  bool delta, ok;
  bool through;    // straight through a cut-out (the camera's ray goes on, for the film's background)
};
/// The diffuse lobe's direction: cosine-weighted about the shading normal, from u in [0, 1)².
SPINDLE_LANE V3 cosineDirection(const SurfaceLane& s, const Basis& frame, float u0, float u1) {
  const float r = std::sqrt(u0);
  const CosSin phi = cosSin2Pi(u1);
  const V3 l{r * phi.c, r * phi.s, std::sqrt(std::max(0.0f, 1 - u0))};
  return l.x * frame.t + l.y * frame.b + l.z * s.n;
}

/// kSmoothOnly: the caller knows smoothSamplingCovers(s), and the microfacet normal is
/// not drawn (the same bits).
template <unsigned kLobes = kAllLobes, bool kSmoothOnly = false>
SPINDLE_LANE BsdfSample sampleBsdf(const SurfaceLane& s, const Basis& frame, float u0, float u1, float u2) {
  auto world = [&](V3 l) SPINDLE_LANE_LAMBDA { return l.x * frame.t + l.y * frame.b + l.z * s.n; };
  const V3 woL{dot(s.wo, frame.t), dot(s.wo, frame.b), std::max(dot(s.wo, s.n), 1e-6f)};
  const float co = woL.z;
  // The lobe: diffuse, the dielectric interface, conductor, a cut-out's way through, coat.
  const float c1 = s.pd, c2 = c1 + s.ps, c3 = c2 + s.pm, c4 = c3 + s.pp;
  const bool isD = u2 < c1, isI = !isD & (u2 < c2), isM = !isD & !isI & (u2 < c3), isP = !isD & !isI & !isM & (u2 < c4);
  const bool isC = !isD & !isI & !isM & !isP;
  const float alpha = selectF(isC, s.alphaC, s.alpha);
  const bool smooth = (!isD) & (isP | (alpha < kSmoothAlpha));
  // A visible normal (the shading normal itself for a delta lobe).
  V3 h = s.n;
  if constexpr (!kSmoothOnly) {
    const V3 hL = sampleVisibleNormal(woL, std::max(alpha, 1e-4f), u0, u1);
    h = smooth ? s.n : world(hL);
  }
  const float oh = std::min(std::max(dot(s.wo, h), 1e-6f), 1.0f);
  const V3 reflected = reflectAbout(s.wo, h);
  const Fresnel fr = fresnelDielectric(oh, s.eta);
  const bool thin = s.thin != 0;
  const float F = selectF(thin, thinSheetReflectance(fr.F), fr.F);
  // The interface reflects or transmits by its weights at this facet (u2 again, within
  // the interface's share of [0, 1)).
  const float pr = reflectChance(s, F);
  const bool isT = isI & !((u2 - c1) / s.ps < pr), isS = isI & !isT;
  const float pick = selectF(isD, c1, selectF(isI, s.ps * selectF(isT, 1 - pr, pr), selectF(isM, s.pm, selectF(isP, s.pp, 1 - c4))));
  const V3 refracted = refractAbout(s.wo, h, s.eta, fr.cosT);
  const V3 sheet = reflected - (2 * dot(reflected, s.n)) * s.n;
  const V3 tDir{selectF(thin, sheet.x, refracted.x), selectF(thin, sheet.y, refracted.y), selectF(thin, sheet.z, refracted.z)};
  const V3 diffuseDir = cosineDirection(s, frame, u0, u1);
  BsdfSample out;
  const V3 thru = -1.0f * s.wo;
  out.wi = {selectF(isD, diffuseDir.x, selectF(isT, tDir.x, selectF(isP, thru.x, reflected.x))),
            selectF(isD, diffuseDir.y, selectF(isT, tDir.y, selectF(isP, thru.y, reflected.y))),
            selectF(isD, diffuseDir.z, selectF(isT, tDir.z, selectF(isP, thru.z, reflected.z)))};
  // A delta lobe's weight: its own at μo over its chance; else the BSDF's over its density.
  const BsdfValue f = evalBsdf<kLobes>(s, out.wi);
  const float Fc = fresnelDielectric(oh, s.etaC).F;
  const float tScale = selectF(thin, 1.0f, 1 / (s.eta * s.eta));
  for (int k = 0; k < 3; ++k) {
    const float fm = conductorFresnel(oh, s.f0[k], s.fb[k]);
    const float lobe =
        selectF(isS, s.ks[k] * F, selectF(isT, s.kt[k] * (1 - F) * tScale, selectF(isM, s.km[k] * fm, selectF(isP, s.pass, s.kc * Fc))));
    out.weight[k] = selectF(smooth, lobe / pick, f.fcos[k] / f.pdf);
  }
  const float side = dot(out.wi, s.ng), shade = dot(out.wi, s.n);
  const float away = selectF(isT | isP, -1.0f, 1.0f);  // the side its lobe scatters to
  const bool rightSide = (away * side > 0) & (away * shade > 0);
  const bool finiteDir = finiteF(out.wi.x + out.wi.y + out.wi.z), finiteWeight = finiteF(out.weight[0] + out.weight[1] + out.weight[2]);
  const bool tirFail = isT & !thin & !(fr.F < 1);
  out.ok = rightSide & finiteDir & finiteWeight & !tirFail & (pick > 0) & (smooth | (f.pdf > 0));
  out.pdf = selectF(smooth, 0.0f, f.pdf);
  out.etaScale = selectF(isT & !thin, s.eta * s.eta, 1.0f);
  out.delta = smooth;
  out.through = isP;
  (void)co;
  return out;
}


/// Whether sampleDiffuseBsdf gives sampleBsdf<kLobeDiffuse>'s result at lane s: its lobe
/// chances give [0, 1) to the diffuse lobe and a cut-out's way through alone (no chance
/// of the dielectric interface or the conductor, and none left over for the coat, with
/// the sums in sampleBsdf's order).
SPINDLE_LANE bool diffuseSamplingCovers(const SurfaceLane& s) {
  const float c4 = ((s.pd + s.ps) + s.pm) + s.pp;
  return (s.ps == 0) & (s.pm == 0) & (c4 >= 1);
}

/// Whether every lobe sampleBsdf can pick at lane s, other than the diffuse one (whose
/// sample does not read the microfacet normal) and the way through, is a delta lobe: then
/// sampleBsdf<kLobes, true> gives sampleBsdf<kLobes>'s result without drawing a normal.
SPINDLE_LANE bool smoothSamplingCovers(const SurfaceLane& s) {
  const float c4 = ((s.pd + s.ps) + s.pm) + s.pp;
  const bool smooth = s.alpha < kSmoothAlpha, smoothC = s.alphaC < kSmoothAlpha;
  return ((s.ps == 0) | smooth) & ((s.pm == 0) | smooth) & ((c4 >= 1) | smoothC);
}

/// sampleBsdf<kLobeDiffuse> where diffuseSamplingCovers(s): the diffuse lobe or the way
/// through, without the microfacet normal, the Fresnel factors and the refraction that
/// only the other lobes' samples read (the path integrator's packets of diffuse surfaces
/// sampled them for nothing). The same bits.
SPINDLE_LANE BsdfSample sampleDiffuseBsdf(const SurfaceLane& s, const Basis& frame, float u0, float u1, float u2) {
  const bool isD = u2 < s.pd, isP = !isD;  // (u2 < 1 <= pd + pp)
  const float pick = selectF(isD, s.pd, s.pp);
  const V3 diffuseDir = cosineDirection(s, frame, u0, u1);
  BsdfSample out;
  const V3 thru = -1.0f * s.wo;
  out.wi = {selectF(isD, diffuseDir.x, thru.x), selectF(isD, diffuseDir.y, thru.y), selectF(isD, diffuseDir.z, thru.z)};
  const BsdfValue f = evalBsdf<kLobeDiffuse>(s, out.wi);
  for (int k = 0; k < 3; ++k) out.weight[k] = selectF(isP, s.pass / pick, f.fcos[k] / f.pdf);
  const float side = dot(out.wi, s.ng), shade = dot(out.wi, s.n);
  const float away = selectF(isP, -1.0f, 1.0f);
  const bool rightSide = (away * side > 0) & (away * shade > 0);
  const bool finiteDir = finiteF(out.wi.x + out.wi.y + out.wi.z), finiteWeight = finiteF(out.weight[0] + out.weight[1] + out.weight[2]);
  out.ok = rightSide & finiteDir & finiteWeight & (pick > 0) & (isP | (f.pdf > 0));
  out.pdf = selectF(isP, 0.0f, f.pdf);
  out.etaScale = 1.0f;
  out.delta = isP;
  out.through = isP;
  return out;
}

}  // namespace spindle::SPINDLE_KERNEL_NS
