#pragma once
// The lights: each kind in render-ready form (made once per Renderer, or per frame for
// the emitting objects), and the one definition of how it is sampled from a point, with
// what density, and where a ray meets it, for both integrators and for the scalar
// reference of the tests (tests/light_agreement_test.cpp). Light units: a point light of
// intensity I gives irradiance I / d² on a surface facing it; a directional light of
// intensity E gives E (on a white diffuse surface, radiance E / π); an area light of
// intensity I is seen from far away as a point light of intensity I; the sky and
// emission are radiance.
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "trace/lane_math.h"
#include "spindle/scene/scene.h"

namespace spindle {

struct Light {
  LightType type = LightType::Point;
  AreaShape shape = AreaShape::Rectangle;
  glm::vec3 position{0}, direction{0, 0, -1};  // direction: travel (directional) or facing (rectangle)
  glm::vec3 edgeU{1, 0, 0}, edgeV{0, 1, 0};     // rectangle edges (full width and height)
  glm::vec3 power{1};                           // colour × intensity
  float radius = 0.5f;
  int samples = 1;  // shadow rays per shading point
  // An area light's emitting area and radiance (one-sided rectangle: power / area;
  // sphere: power / (π R²)), so that from far away it is a point light of `power`.
  float area = 0;
  glm::vec3 radiance{0};
};

Light makeLight(const LightDesc& desc);

/// A light of one point or one direction (no area: light sampling finds it exactly, BSDF
/// sampling never), as the path integrator picks among them with the sky. Every dispatch
/// on LightType is a switch without a default, so a new type is a compile error
/// (-Wswitch) wherever it is not handled yet.
constexpr bool isDeltaLight(LightType type) {
  switch (type) {
    case LightType::Point:
    case LightType::Directional: return true;
    case LightType::Area: return false;
  }
  return false;
}

/// The sky: `bottom` at and below the horizon, blending to `top` at the zenith. The one
/// definition of its radiance, for the lane loops and the scalar code alike.
struct Background {
  glm::vec3 top, bottom;
  /// The radiance seen along a unit direction whose z is `dz`.
  SPINDLE_LANE glm::vec3 at(float dz) const {
    const float t = std::min(std::max(dz, 0.0f), 1.0f);
    return bottom + (top - bottom) * t;
  }
};

/// An emitting object that the path integrator samples by area: its triangles in world
/// space at the frame's time. (Objects that move in the shutter are found by BSDF
/// sampling alone: their triangles are elsewhere at each ray's time.)
struct Emitter {
  glm::vec3 emission{0};
  std::vector<glm::vec3> corner, edge1, edge2;  // per triangle: a vertex and the edges from it
  // Walker's alias table over the triangles by area: slot k of n is picked with chance
  // 1/n, and keeps triangle k with chance `keep[k]`, else gives `alias[k]`.
  std::vector<float> keep;
  std::vector<std::uint32_t> alias;
  float area = 0;
  float pick = 0;  // the chance that a light sample picks this emitter (∝ area × mean emission)
};

}  // namespace spindle

namespace spindle::SPINDLE_KERNEL_NS {

/// A light sample seen from a point: whether there is one, the direction towards it, how
/// far a shadow ray goes (short of the light), the radiance arriving divided by the
/// sample's density (Li), and that density in solid angle (0: a point or directional
/// light, which no BSDF ray can find).
struct LightSample {
  bool ok;
  V3 wi;
  float tfar;
  float Li[3];
  float pdf;
};

/// A point light seen from (px, py, pz): the unit direction to it, 1/d and d². A shadow
/// ray stops at d = d² · invD; the irradiance is power · invD².
struct PointLightGeometry {
  float wix, wiy, wiz, invD, d2;
};
SPINDLE_LANE PointLightGeometry pointLightGeometry(const glm::vec3& position, float px, float py, float pz) {
  const float lx = position.x - px, ly = position.y - py, lz = position.z - pz;
  const float d2 = lx * lx + ly * ly + lz * lz;
  const float invD = 1.0f / std::sqrt(d2);
  return {lx * invD, ly * invD, lz * invD, invD, d2};
}

SPINDLE_LANE LightSample samplePointLight(const Light& l, float px, float py, float pz) {
  const PointLightGeometry g = pointLightGeometry(l.position, px, py, pz);
  const float e = g.invD * g.invD;
  return {g.d2 > 0, {g.wix, g.wiy, g.wiz}, g.d2 * g.invD * (1 - 1e-4f), {l.power.x * e, l.power.y * e, l.power.z * e}, 0.0f};
}

SPINDLE_LANE LightSample sampleDirectionalLight(const Light& l) {
  return {true, -1.0f * v3(l.direction), 1e30f, {l.power.x, l.power.y, l.power.z}, 0.0f};
}

/// 1 - cos of the half-angle of the cone that a sphere of radius² r2 at distance² dc2
/// subtends, in the form that stays exact for small spheres: the cone's solid angle / 2π.
SPINDLE_LANE float coneOneMinusCos(float r2, float dc2) {
  const float sinMax2 = r2 / dc2, cosMax = std::sqrt(1 - sinMax2);
  return sinMax2 / (1 + cosMax);
}

/// An area light seen from o: a sampled direction, the distance, and the density.
struct AreaSample {
  V3 wi;
  float distance, pdf;
};

/// A point of a rectangle (uniform by area) or a direction into the cone a sphere
/// subtends (uniform in solid angle), from (u1, u2) in [0, 1)²; false when o sees none
/// (behind a rectangle, inside a sphere).
SPINDLE_LANE bool sampleArea(const Light& l, V3 o, float u1, float u2, AreaSample& out) {
  if (l.shape == AreaShape::Rectangle) {
    const V3 q = v3(l.position) + (u1 - 0.5f) * v3(l.edgeU) + (u2 - 0.5f) * v3(l.edgeV);
    const V3 d = q - o;
    const float d2 = dot(d, d), dist = std::sqrt(d2);
    out.wi = (1 / dist) * d;
    const float cosL = -dot(out.wi, v3(l.direction));
    if (!(cosL > 0)) return false;
    out.distance = dist, out.pdf = d2 / (l.area * cosL);
    return std::isfinite(out.pdf);
  }
  const V3 toC = v3(l.position) - o;
  const float dc2 = dot(toC, toC), r2 = l.radius * l.radius;
  if (!(dc2 > r2 * 1.0002f)) return false;  // inside, or on it
  const float dc = std::sqrt(dc2), oneMinusCosMax = coneOneMinusCos(r2, dc2);
  const float cosT = 1 - u1 * oneMinusCosMax, sinT = std::sqrt(std::max(0.0f, 1 - cosT * cosT));
  const CosSin phi = cosSin2Pi(u2);
  const V3 w = (1 / dc) * toC;
  const Basis frame = basisAround(w);
  out.wi = normalized((sinT * phi.c) * frame.t + (sinT * phi.s) * frame.b + cosT * w);
  const float proj = dot(toC, out.wi);
  out.distance = proj - std::sqrt(std::max(0.0f, proj * proj - (dc2 - r2)));
  out.pdf = 1 / (kTwoPiF * oneMinusCosMax);
  return out.distance > 0;
}

/// sampleArea as a light sample for `samples` of them (each worth 1 / samples).
SPINDLE_LANE LightSample sampleAreaLight(const Light& l, V3 o, float u1, float u2, int samples) {
  AreaSample a{};
  const bool ok = sampleArea(l, o, u1, u2, a);
  const float k1 = 1 / (a.pdf * static_cast<float>(samples));
  return {ok, a.wi, a.distance * (1 - 1e-4f), {l.radiance.x * k1, l.radiance.y * k1, l.radiance.z * k1}, a.pdf};
}

/// Where a ray from o along d meets an area light's emitting side before tMax: the
/// distance, and the density with which sampleArea() would have picked d from o.
SPINDLE_LANE bool hitArea(const Light& l, V3 o, V3 d, float tMax, float& t, float& pdf) {
  if (l.shape == AreaShape::Rectangle) {
    const V3 n = v3(l.direction);
    const float cosL = -dot(d, n);
    if (!(cosL > 0)) return false;  // its back, or edge-on
    t = dot(v3(l.position) - o, n) / -cosL;
    if (!(t > 0 && t < tMax)) return false;
    const V3 q = (o + t * d) - v3(l.position);
    const float eu2 = dot(v3(l.edgeU), v3(l.edgeU)), ev2 = dot(v3(l.edgeV), v3(l.edgeV));
    const float qu = dot(q, v3(l.edgeU)), qv = dot(q, v3(l.edgeV));  // |edge| x the offset along it
    if (!(std::abs(qu) <= 0.5f * eu2 && std::abs(qv) <= 0.5f * ev2)) return false;
    pdf = t * t / (l.area * cosL);
    return std::isfinite(pdf);
  }
  const V3 oc = o - v3(l.position);
  const float r2 = l.radius * l.radius, dc2 = dot(oc, oc);
  if (!(dc2 > r2 * 1.0002f)) return false;
  const float bq = dot(oc, d), disc = bq * bq - (dc2 - r2);
  if (!(disc >= 0)) return false;
  t = -bq - std::sqrt(disc);
  if (!(t > 0 && t < tMax)) return false;
  pdf = 1 / (kTwoPiF * coneOneMinusCos(r2, dc2));
  return true;
}

/// The sky as a light: its luminance (the mean of R, G, B) is a + c·z above the horizon
/// and a below. A ground plane hides the half of the sky on its other side, so a point's
/// samples keep to the half it can see: its side of the ground (SkySide).
enum SkySide { kBoth = 0, kAbove = 1, kBelow = 2 };
struct SkyLuminance {
  float a = 0, c = 0;
};
inline SkyLuminance skyLuminance(const Background& sky) {
  const float a = (sky.bottom.x + sky.bottom.y + sky.bottom.z) * (1.0f / 3);
  return {a, (sky.top.x + sky.top.y + sky.top.z) * (1.0f / 3) - a};
}

/// The sky's luminance integrated over its upper and lower halves (over 2π), as far as
/// a point on `side` of the ground sees them.
SPINDLE_LANE void skyHalves(SkyLuminance L, int side, float& up, float& low) {
  up = selectF(side == kBelow, 0.0f, L.a + 0.5f * L.c);
  low = selectF(side == kAbove, 0.0f, L.a);
}

/// The density with which skySample picks a direction of height dz from a point on `side`.
SPINDLE_LANE float skyPdf(SkyLuminance L, float dz, int side) {
  float up, low;
  skyHalves(L, side, up, low);
  const float total = up + low;
  const bool hidden = ((side == kAbove) & (dz < 0)) | ((side == kBelow) & (dz > 0));
  const float y = selectF(dz > 0, L.a + L.c * std::min(dz, 1.0f), L.a);
  return selectF((total > 0) & !hidden, y / (kTwoPiF * total), 0.0f);
}

/// A direction into the sky by its luminance, over the halves (up, low: skyHalves) a
/// point on `side` sees, from (u0, u1) in [0, 1)².
SPINDLE_LANE LightSample skySample(const Background& sky, SkyLuminance L, float up, float low, int side, float u0, float u1) {
  // Above: z in [0, 1] with density ∝ a + c·z, the inverse of its quadratic CDF in the
  // form that stays exact as c goes to 0. Below: uniform.
  const float pUp = up / (up + low);
  const float v = u0 / pUp, K = L.a + 0.5f * L.c;
  const float root = L.a + std::sqrt(std::max(0.0f, L.a * L.a + 2 * L.c * v * K));
  const float zUp = selectF(root > 0, std::min(1.0f, 2 * v * K / root), 0.0f);
  const float z = selectF(u0 < pUp, zUp, -(u0 - pUp) / (1 - pUp));
  const float r = std::sqrt(std::max(0.0f, 1 - z * z));
  const CosSin phi = cosSin2Pi(u1);
  const float pdf = skyPdf(L, z, side);
  const glm::vec3 Ls = sky.at(z);
  return {static_cast<bool>((up + low > 0) & (pdf > 0)), {r * phi.c, r * phi.s, z}, 1e30f, {Ls.x / pdf, Ls.y / pdf, Ls.z / pdf}, pdf};
}

/// The density (solid angle) with which light sampling picks a point of an emitter seen
/// at distance² d2 and cosine cosE: the emitter's pick over its area, to solid angle.
SPINDLE_LANE float emitterPdf(const Emitter& em, float d2, float cosE) { return em.pick / em.area * d2 / cosE; }

/// A point on the emitting objects seen from o: one of them by its power (u0), a
/// triangle by its area (u1, an alias table's slot and coin), a point on it (u2, u3).
inline LightSample emitterSample(const std::vector<Emitter>& emitters, V3 o, const float u[4]) {
  const LightSample none{false, {0, 0, 1}, 0, {0, 0, 0}, 0};
  size_t e = 0;
  for (float acc = emitters[0].pick; e + 1 < emitters.size() && !(u[0] < acc); acc += emitters[++e].pick) {
  }
  const Emitter& em = emitters[e];
  const size_t n = em.keep.size();
  const float slot = u[1] * static_cast<float>(n);
  const size_t k = std::min(n - 1, static_cast<size_t>(slot));
  const size_t lo = slot - static_cast<float>(k) < em.keep[k] ? k : em.alias[k];
  const float su = std::sqrt(u[2]), b1 = su * (1 - u[3]), b2 = su * u[3];
  const V3 e1 = v3(em.edge1[lo]), e2 = v3(em.edge2[lo]);
  const V3 x = (v3(em.corner[lo]) + b1 * e1) + b2 * e2;
  const V3 nrm{e1.y * e2.z - e1.z * e2.y, e1.z * e2.x - e1.x * e2.z, e1.x * e2.y - e1.y * e2.x};
  const V3 d = x - o;
  const float d2 = dot(d, d), dist = std::sqrt(d2);
  if (!(dist > 0)) return none;
  const V3 wi = (1 / dist) * d;
  const float cosE = std::abs(dot(nrm, wi)) / std::sqrt(dot(nrm, nrm));
  if (!(cosE > 0)) return none;
  const float pl = emitterPdf(em, d2, cosE);
  return {true, wi, dist * (1 - 1e-4f), {em.emission.x / pl, em.emission.y / pl, em.emission.z / pl}, pl};
}

}  // namespace spindle::SPINDLE_KERNEL_NS
