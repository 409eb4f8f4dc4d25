#pragma once
// The microfacet model of the materials (bsdf.h): the GGX (Trowbridge-Reitz) distribution
// with height-correlated Smith masking, the sampling of its visible normals (Heitz 2018),
// the exact unpolarised Fresnel factor of a dielectric, and OpenPBR's F82-tint Fresnel of
// a conductor. Cosines are taken against the shading normal, which faces the viewer; α is
// OpenPBR's roughness squared. Plain float arithmetic and sqrt only (lane_math.h), so that
// every instruction set gives the same bits; the build-time tables
// (microfacet_tables_gen.cpp) integrate these same definitions.
#include <algorithm>
#include <cmath>

#include "trace/lane_math.h"

namespace spindle::SPINDLE_KERNEL_NS {

/// Below this α a lobe is smooth: a perfect mirror or refraction, a delta lobe that light
/// sampling cannot reach (OpenPBR roughness < 0.0316).
inline constexpr float kSmoothAlpha = 1e-3f;

/// The GGX distribution of normals at cos θh = c, with a2 = α².
SPINDLE_LANE float ggxD(float c, float a2) {
  const float t = c * c * (a2 - 1) + 1;
  return selectF(c > 0, a2 / (kPiF * t * t), 0.0f);
}

/// sqrt(c² + α²(1 - c²)): Smith's Λ for a direction at cos θ = c is (this / c - 1) / 2.
SPINDLE_LANE float smithRoot(float c, float a2) { return std::sqrt(std::max(0.0f, c * c + a2 * (1 - c * c))); }

/// Smith's masking of one direction, G1 = 1 / (1 + Λ).
SPINDLE_LANE float smithG1(float c, float a2) { return 2 * c / (c + smithRoot(c, a2)); }

/// Height-correlated masking-shadowing of two directions at |cos| co and ci:
/// G2 = 1 / (1 + Λo + Λi).
SPINDLE_LANE float smithG2(float co, float ci, float a2) {
  return 2 * co * ci / (ci * smithRoot(co, a2) + co * smithRoot(ci, a2));
}

/// A visible normal for the viewer at (x, y, z) in the tangent frame (z > 0), from
/// u0, u1 in [0, 1): Heitz 2018, "Sampling the GGX Distribution of Visible Normals".
/// Its density over normals is G1(wo) max(0, wo·h) D(h) / cos θo.
SPINDLE_LANE V3 sampleVisibleNormal(V3 wo, float alpha, float u0, float u1) {
  const V3 vh = normalized(V3{alpha * wo.x, alpha * wo.y, wo.z});
  const float lensq = vh.x * vh.x + vh.y * vh.y;
  const float inv = 1 / std::sqrt(lensq);
  const bool flat = !(lensq > 1e-12f);
  const V3 t1{selectF(flat, 1.0f, -vh.y * inv), selectF(flat, 0.0f, vh.x * inv), 0.0f};
  const V3 t2{vh.y * t1.z - vh.z * t1.y, vh.z * t1.x - vh.x * t1.z, vh.x * t1.y - vh.y * t1.x};
  const float r = std::sqrt(u0);
  const CosSin phi = cosSin2Pi(u1);
  const float p1 = r * phi.c, s = 0.5f * (1 + vh.z);
  const float p2 = (1 - s) * std::sqrt(std::max(0.0f, 1 - p1 * p1)) + s * (r * phi.s);
  const float p3 = std::sqrt(std::max(0.0f, 1 - p1 * p1 - p2 * p2));
  const V3 nh = p1 * t1 + p2 * t2 + p3 * vh;
  return normalized(V3{alpha * nh.x, alpha * nh.y, std::max(1e-6f, nh.z)});
}

/// The exact Fresnel reflectance of unpolarised light meeting a dielectric at cos θ = c
/// (0 < c <= 1) from the side of relative index 1, the other side's being eta (> 0); 1
/// under total internal reflection. cosT: the refracted ray's cosine (0 there).
struct Fresnel {
  float F, cosT;
};
SPINDLE_LANE Fresnel fresnelDielectric(float c, float eta) {
  const float sin2T = (1 - c * c) / (eta * eta);
  const bool tir = !(sin2T < 1);
  const float cosT = std::sqrt(std::max(0.0f, 1 - sin2T));
  const float rs = (c - eta * cosT) / (c + eta * cosT), rp = (eta * c - cosT) / (eta * c + cosT);
  return {selectF(tir, 1.0f, 0.5f * (rs * rs + rp * rp)), selectF(tir, 0.0f, cosT)};
}

/// The reflectance of a thin dielectric sheet: both faces and the light bouncing between
/// them, R + T²R / (1 - R²) with T = 1 - R.
SPINDLE_LANE float thinSheetReflectance(float R) { return selectF(R < 1, R + (1 - R) * (1 - R) * R / (1 - R * R), 1.0f); }

/// (1 - c)^5 and (1 - c)^6.
SPINDLE_LANE float pow5(float x) { return (x * x) * (x * x) * x; }

/// OpenPBR's conductor Fresnel (Hoffman's F82-tint): Schlick's from f0, less a term that
/// makes the reflectance at cos θ = 1/7 (82°) f0's Schlick value times `tint`.
/// `b` is that term's coefficient, conductorB(f0, tint), fixed per material.
SPINDLE_LANE float conductorFresnel(float c, float f0, float b) {
  const float m = 1 - c, m5 = pow5(m);
  return std::min(1.0f, std::max(0.0f, f0 + (1 - f0) * m5 - b * c * m5 * m));
}
SPINDLE_LANE float conductorB(float f0, float tint) {
  constexpr float cBar = 1.0f / 7, m = 1 - cBar;
  const float schlick = f0 + (1 - f0) * pow5(m);
  return schlick * (1 - tint) / (cBar * pow5(m) * m);
}

/// A direction's mirror image about the unit normal h.
SPINDLE_LANE V3 reflectAbout(V3 w, V3 h) { return (2 * dot(w, h)) * h - w; }

/// The refracted direction of wo (towards the viewer) through a facet of normal h on
/// wo's side, into the side of relative index eta, given the refracted cosine cosT.
SPINDLE_LANE V3 refractAbout(V3 wo, V3 h, float eta, float cosT) {
  const float c = dot(wo, h);
  return (c / eta - cosT) * h - (1 / eta) * wo;
}

}  // namespace spindle::SPINDLE_KERNEL_NS
