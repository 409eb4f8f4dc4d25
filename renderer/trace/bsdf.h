#pragma once
// The materials: each in render-ready form (made once per Renderer), and the one
// definition of the BSDF, its value, its density and its sampling, for both integrators
// and for the scalar reference of the tests (tests/light_agreement_test.cpp).
//
// With r = reflectivity and s = specular, a mirror takes r of the energy; of the rest, the
// glossy lobe takes s and the diffuse lobe (colour / π) 1 - s. The glossy lobe is the
// Blinn-Phong distribution of half vectors, D(h) = (e + 1) / (2π) (n·h)^e, as a BRDF that
// importance sampling reproduces exactly: f·cosθi = D(h) / (4 wo·h). Its albedo is the
// chance that the mirrored direction stays above the surface (the table in
// scenes/README.md), so no material reflects more than it receives.
#include <glm/glm.hpp>

#include "trace/lane_math.h"
#include "spindle/scene/scene.h"

namespace spindle {

struct Material {
  glm::vec3 albedo{0.8f};
  float specular = 0, exponent = 1, reflectivity = 0;
  glm::vec3 emission{0};
};

Material makeMaterial(const MaterialDesc& desc);

}  // namespace spindle

namespace spindle::SPINDLE_KERNEL_NS {

/// One lane's surface as the BSDF sees it: the shading and geometric normals and the
/// direction to the viewer (unit vectors, the normals on the viewer's side), and the
/// material's parameters there.
struct SurfaceLane {
  V3 n, ng, wo;
  float albedo[3];
  float spec, expo, refl;
};

/// The BSDF towards wi: f·cosθi of the diffuse and glossy lobes, and the density with
/// which sampleBsdf picks wi (solid angle; the mirror's share never picks it). Zero below
/// the shading or geometric surface. kGlossy = false leaves the glossy lobe out: the same
/// bits where spec is 0.
struct BsdfValue {
  float fcos[3], pdf;
};
template <bool kGlossy = true>
SPINDLE_LANE BsdfValue evalBsdf(const SurfaceLane& s, V3 wi) {
  const float cosI = dot(s.n, wi);
  const bool above = (cosI > 0) & (dot(s.ng, wi) > 0);
  const float diffuse = (1 - s.spec) * cosI * (1 / kPiF);
  float glossy = 0;
  if constexpr (kGlossy) {
    const V3 h = normalized(s.wo + wi);
    const float nh = std::max(0.0f, dot(s.n, h)), oh = dot(s.wo, h);
    const float lobe = s.spec * (s.expo + 1) * (0.5f / kPiF) * powPlain(nh, s.expo) / (4 * oh);
    glossy = selectF((s.spec > 0) & (oh > 0), lobe, 0.0f);
  }
  const float keep = 1 - s.refl;
  BsdfValue v;
  for (int c = 0; c < 3; ++c) v.fcos[c] = selectF(above, keep * (s.albedo[c] * diffuse + glossy), 0.0f);
  v.pdf = selectF(above, keep * (diffuse + glossy), 0.0f);
  return v;
}

/// The mirror direction of the viewer's about the shading normal.
SPINDLE_LANE V3 mirrorDirection(const SurfaceLane& s) {
  const V3 d = -1.0f * s.wo;
  return normalized(d - (2 * dot(d, s.n)) * s.n);
}

/// A direction from the BSDF: the mirror with chance r, else the glossy lobe with chance
/// s, else the diffuse lobe, from u in [0, 1)³ and the tangent frame around the shading
/// normal; the sample's weight f·cosθ / pdf (1 for the mirror), its density (0: the
/// mirror's), and whether it is one (above the surface, finite).
struct BsdfSample {
  V3 wi;
  float weight[3];
  float pdf;
  bool mirror, ok;
};
SPINDLE_LANE BsdfSample sampleBsdf(const SurfaceLane& s, const Basis& frame, float u0, float u1, float u2) {
  auto local = [&](float x, float y, float z) SPINDLE_LANE_LAMBDA { return x * frame.t + y * frame.b + z * s.n; };
  const V3 mirrored = mirrorDirection(s);
  const CosSin phi = cosSin2Pi(u1);
  // Glossy: a half vector from D, mirrored.
  const float cosH = powPlain(u0, 1 / (s.expo + 1)), sinH = std::sqrt(std::max(0.0f, 1 - cosH * cosH));
  const V3 h = local(sinH * phi.c, sinH * phi.s, cosH);
  const float oh = dot(s.wo, h);
  const V3 glossyDir = (2 * oh) * h - s.wo;
  // Diffuse: cosine-weighted.
  const float r = std::sqrt(u0);
  const V3 diffuseDir = local(r * phi.c, r * phi.s, std::sqrt(std::max(0.0f, 1 - u0)));
  const bool mirror = u2 < s.refl;
  const bool glossy = !mirror & ((u2 - s.refl) < s.spec * (1 - s.refl));
  BsdfSample out;
  out.wi = {selectF(mirror, mirrored.x, selectF(glossy, glossyDir.x, diffuseDir.x)),
            selectF(mirror, mirrored.y, selectF(glossy, glossyDir.y, diffuseDir.y)),
            selectF(mirror, mirrored.z, selectF(glossy, glossyDir.z, diffuseDir.z))};
  const BsdfValue f = evalBsdf(s, out.wi);
  for (int c = 0; c < 3; ++c) out.weight[c] = selectF(mirror, 1.0f, f.fcos[c] / f.pdf);
  const bool finiteDir = finiteF(out.wi.x + out.wi.y + out.wi.z), finiteWeight = finiteF(out.weight[0] + out.weight[1] + out.weight[2]);
  const bool mirrorOk = (dot(out.wi, s.ng) > 0) & finiteDir;
  const bool lobeOk = (!glossy | (oh > 0)) & (f.pdf > 0) & finiteWeight;
  out.ok = (mirror & mirrorOk) | (!mirror & lobeOk);
  out.pdf = selectF(mirror, 0.0f, f.pdf);
  out.mirror = mirror;
  return out;
}

/// The share of light arriving evenly from all directions that the BSDF returns (its
/// albedo) in a channel of diffuse albedo `albedo`, the glossy lobe's taken as 1 (it is 1
/// but at grazing angles: scenes/README.md's table), the mirror's share left out: what
/// `ambient` light gives, and the path integrator's estimate of the sky.
SPINDLE_LANE float uniformAlbedo(float albedo, float spec, float refl) { return (1 - refl) * ((1 - spec) * albedo + spec); }

}  // namespace spindle::SPINDLE_KERNEL_NS
