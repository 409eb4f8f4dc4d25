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
#include <cstdint>
#if defined(__AVX512F__)
#include <immintrin.h>
#endif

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

/// One curve of kTableMu nodes at each lane's (at, frac): t[at] + frac·(t[at + 1] − t[at]).
/// On AVX-512 the 32 nodes are two registers and each lookup a permute (a gather there
/// is the costlier way to the same values); the arithmetic is the loop's: the same bits.
SPINDLE_LANE void curveLanes(const float* t, const std::int32_t at[N], const float frac[N], float out[N]) {
#if defined(__AVX512F__)
  static_assert(kTableMu == 32 && N == 16, "a curve in two registers, a packet in one");
  const __m512 lo = _mm512_loadu_ps(t), hi = _mm512_loadu_ps(t + 16);
  const __m512i i0 = _mm512_loadu_si512(at), i1 = _mm512_add_epi32(i0, _mm512_set1_epi32(1));
  const __m512 a = _mm512_permutex2var_ps(lo, i0, hi), b = _mm512_permutex2var_ps(lo, i1, hi);
  _mm512_storeu_ps(out, _mm512_add_ps(a, _mm512_mul_ps(_mm512_loadu_ps(frac), _mm512_sub_ps(b, a))));
#else
  for (int i = 0; i < N; ++i) out[i] = t[at[i]] + frac[i] * (t[at[i] + 1] - t[at[i]]);
#endif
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
