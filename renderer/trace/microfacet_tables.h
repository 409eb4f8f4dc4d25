#pragma once
// The albedos of the single-scattering lobes, which energy compensation (bsdf.h) divides
// by and the layers of a material scale by: integrated at build time by
// microfacet_tables_gen.cpp from the definitions in microfacet.h and bsdf.h (the build
// writes microfacet_tables.cpp), not typed in. Axes: cos θo at i / (kTableMu - 1),
// OpenPBR roughness at j / (kTableRough - 1) (α = roughness²), and the index of
// refraction at 1 + 2k / (kTableEta - 1); side 0 is the outside of a surface (relative
// index η), side 1 its inside (1 / η). Looked up by linear interpolation (lookups below),
// the same bits on every instruction set.
#include <algorithm>

#include "trace/lane_math.h"

namespace spindle {

inline constexpr int kTableMu = 32, kTableRough = 32, kTableEta = 32;

/// GGX reflection with a Fresnel factor of 1: what a white conductor keeps of one scattering.
extern const float kConductorAlbedo[kTableRough][kTableMu];
/// A dielectric interface's reflection plus transmission (energy, not radiance), with the
/// exact Fresnel factor: what a clear dielectric keeps of one scattering.
extern const float kDielectricAlbedo[2][kTableEta][kTableRough][kTableMu];
/// The same interface's reflection alone.
extern const float kDielectricReflectance[2][kTableEta][kTableRough][kTableMu];
/// The Fujii Oren-Nayar lobe's albedo for a white base, over OpenPBR's base_diffuse_roughness
/// (its rows) and cos θ; and its cosine-weighted mean, 2∫E(μ)μ dμ, per row.
extern const float kDiffuseAlbedo[kTableRough][kTableMu];
extern const float kDiffuseMeanAlbedo[kTableRough];

}  // namespace spindle

namespace spindle::SPINDLE_KERNEL_NS {

/// The position x in [0, 1] on an axis of n nodes: the lower node and the weight of the upper.
struct TableCoord {
  int i;
  float f;
};
SPINDLE_LANE TableCoord tableCoord(float x, int n) {
  const float s = std::min(std::max(x, 0.0f), 1.0f) * static_cast<float>(n - 1);
  const int i = std::min(static_cast<int>(s), n - 2);
  return {i, s - static_cast<float>(i)};
}

SPINDLE_LANE float lerp2(const float (&t)[kTableRough][kTableMu], TableCoord r, TableCoord m) {
  const float a = t[r.i][m.i] + m.f * (t[r.i][m.i + 1] - t[r.i][m.i]);
  const float b = t[r.i + 1][m.i] + m.f * (t[r.i + 1][m.i + 1] - t[r.i + 1][m.i]);
  return a + r.f * (b - a);
}

/// kConductorAlbedo at cos θo = mu and roughness r.
SPINDLE_LANE float conductorAlbedo(float mu, float r) {
  return lerp2(kConductorAlbedo, tableCoord(r, kTableRough), tableCoord(mu, kTableMu));
}

/// A dielectric table at cos θo = mu, roughness r, index ior (1..3) on `side`.
SPINDLE_LANE float dielectricTable(const float (&t)[2][kTableEta][kTableRough][kTableMu], int side, float mu, float r, float ior) {
  const TableCoord e = tableCoord((ior - 1) * 0.5f, kTableEta), rc = tableCoord(r, kTableRough), m = tableCoord(mu, kTableMu);
  const float a = lerp2(t[side][e.i], rc, m), b = lerp2(t[side][e.i + 1], rc, m);
  return a + e.f * (b - a);
}

SPINDLE_LANE float diffuseAlbedo(float mu, float sigma) {
  return lerp2(kDiffuseAlbedo, tableCoord(sigma, kTableRough), tableCoord(mu, kTableMu));
}
SPINDLE_LANE float diffuseMeanAlbedo(float sigma) {
  const TableCoord s = tableCoord(sigma, kTableRough);
  return kDiffuseMeanAlbedo[s.i] + s.f * (kDiffuseMeanAlbedo[s.i + 1] - kDiffuseMeanAlbedo[s.i]);
}

}  // namespace spindle::SPINDLE_KERNEL_NS
