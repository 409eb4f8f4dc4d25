// The BSDF (trace/bsdf.h) on its own, analytically: white furnaces (a white conductor, a
// clear dielectric and a coat over white diffuse return all the light they receive at
// every roughness), energy <= 1 over a grid of parameters, the sampling of every lobe
// against its density by a chi-square test (as pbrt-v4 and Mitsuba 3 test theirs), the
// sample weights against the value over the density, and reciprocity of the lobes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "trace/bsdf.h"

using namespace spindle;
using namespace spindle::kernel_baseline;

namespace {

const V3 kN{0, 0, 1};
const Basis kFrame{{1, 0, 0}, {0, 1, 0}};

V3 viewer(float mu) { return {std::sqrt(1 - mu * mu), 0, mu}; }

/// The closure of `d` seen at cos θo = mu, from outside (or inside), flat at the origin.
SurfaceLane lane(const MaterialDesc& d, float mu, int side = 0, bool thin = false) {
  const MaterialTable t = makeMaterialTable({makeMaterial(d)});
  float rough[3];
  SurfaceLane s = setupClosure(materialLane(t, 0, mu, side == 1), mu, side == 1, thin, rough);
  s.n = kN, s.ng = kN, s.wo = viewer(mu);
  return s;
}

/// The energy a closure returns at its μo: the mean of its sample weights, transmitted
/// samples counted as energy (their radiance scaling 1/η² undone).
struct Albedo {
  double total = 0, reflected = 0, transmitted = 0;
};
Albedo albedo(const SurfaceLane& s, int grid = 128) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> uni(0, 1);
  Albedo a;
  for (int i = 0; i < grid; ++i)
    for (int j = 0; j < grid; ++j) {
      const float u0 = (i + uni(rng)) / grid, u1 = (j + uni(rng)) / grid, u2 = uni(rng);
      const BsdfSample b = sampleBsdf(s, kFrame, u0, u1, u2);
      if (!b.ok) continue;
      const bool through = b.wi.z < 0;
      const double scale = through && !s.thin ? double(s.eta) * s.eta : 1.0;
      const double w = (b.weight[0] + b.weight[1] + b.weight[2]) / 3 * scale;
      (through ? a.transmitted : a.reflected) += w;
    }
  a.reflected /= grid * grid, a.transmitted /= grid * grid, a.total = a.reflected + a.transmitted;
  return a;
}

MaterialDesc whiteConductor(double roughness) {
  MaterialDesc d;
  d.baseMetalness = 1, d.baseColor = glm::dvec3(1), d.specularColor = glm::dvec3(1), d.specularRoughness = roughness;
  return d;
}
MaterialDesc clearDielectric(double roughness, double ior = 1.5) {
  MaterialDesc d;
  d.transmissionWeight = 1, d.specularRoughness = roughness, d.specularIor = ior;
  return d;
}

}  // namespace

TEST(BsdfFurnace, WhiteConductorReturnsAllAtEveryRoughness) {
  for (double r : {0.0, 0.25, 0.5, 0.75, 1.0})
    for (float mu : {0.1f, 0.3f, 0.6f, 1.0f}) {
      const Albedo a = albedo(lane(whiteConductor(r), mu));
      EXPECT_NEAR(a.total, 1.0, 0.01) << "roughness " << r << ", cos θo " << mu;
    }
}

TEST(BsdfFurnace, ClearDielectricReturnsAllAtEveryRoughnessFromBothSides) {
  for (double r : {0.0, 0.25, 0.5, 0.75, 1.0})
    for (double ior : {1.33, 1.5, 2.4})
      for (int side : {0, 1})
        for (float mu : {0.2f, 0.5f, 0.9f}) {
          const Albedo a = albedo(lane(clearDielectric(r, ior), mu, side), 384);
          EXPECT_NEAR(a.total, 1.0, 0.01) << "roughness " << r << ", ior " << ior << ", side " << side << ", cos θo " << mu
                                           << " (reflected " << a.reflected << ", transmitted " << a.transmitted << ")";
        }
}

TEST(BsdfFurnace, ThinSheetReturnsAll) {
  for (double r : {0.0, 0.4})
    for (float mu : {0.3f, 0.8f}) {
      MaterialDesc d = clearDielectric(r);
      d.thinWalled = true;
      const Albedo a = albedo(lane(d, mu, 0, true));
      EXPECT_NEAR(a.total, 1.0, r == 0 ? 2e-3 : 0.01) << "roughness " << r << ", cos θo " << mu;
    }
}

TEST(BsdfFurnace, CoatOverWhiteDiffuseReturnsAll) {
  for (double coatRough : {0.0, 0.3, 0.8})
    for (double specWeight : {0.0, 1.0})
      for (float mu : {0.2f, 0.6f, 1.0f}) {
        MaterialDesc d;
        d.baseColor = glm::dvec3(1), d.specularWeight = specWeight, d.coatWeight = 1, d.coatRoughness = coatRough;
        const Albedo a = albedo(lane(d, mu));
        EXPECT_NEAR(a.total, 1.0, 0.01) << "coat roughness " << coatRough << ", specular_weight " << specWeight << ", cos θo " << mu;
      }
}

TEST(BsdfFurnace, WhiteDiffuseReturnsAllAtEveryDiffuseRoughness) {
  for (double sigma : {0.0, 0.5, 1.0})
    for (float mu : {0.2f, 0.7f, 1.0f}) {
      MaterialDesc d;
      d.baseColor = glm::dvec3(1), d.specularWeight = 0, d.baseDiffuseRoughness = sigma;
      EXPECT_NEAR(albedo(lane(d, mu)).total, 1.0, 0.01) << "base_diffuse_roughness " << sigma << ", cos θo " << mu;
    }
}

TEST(BsdfEnergy, NeverMoreThanItReceivesOverAGridOfParameters) {
  for (double metal : {0.0, 0.5, 1.0})
    for (double rough : {0.0, 0.3, 1.0})
      for (double trans : {0.0, 0.6})
        for (double coat : {0.0, 1.0})
          for (float mu : {0.15f, 0.7f}) {
            MaterialDesc d;
            d.baseColor = glm::dvec3(1), d.baseMetalness = metal, d.specularRoughness = rough, d.transmissionWeight = trans;
            d.coatWeight = coat, d.coatRoughness = rough, d.baseDiffuseRoughness = rough;
            const Albedo a = albedo(lane(d, mu), 64);
            EXPECT_LE(a.total, 1.015) << "metal " << metal << ", roughness " << rough << ", transmission " << trans << ", coat "
                                      << coat << ", cos θo " << mu;
            EXPECT_GT(a.total, 0.5);  // (and loses little: a white material)
          }
}

namespace {

/// Pearson's chi-square of the directions sampleBsdf draws (its non-delta ones) against
/// the density evalBsdf gives, over a grid of (cos θ, φ) cells on the whole sphere,
/// cells expected to hold under 5 merged; returns the p-value (Wilson-Hilferty).
double chiSquareP(const SurfaceLane& s, int samples = 200000) {
  constexpr int kTheta = 20, kPhi = 40;
  std::vector<double> observed(kTheta * kPhi, 0), expected(kTheta * kPhi, 0);
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> uni(0, 1);
  int drawn = 0;
  for (int k = 0; k < samples; ++k) {
    const BsdfSample b = sampleBsdf(s, kFrame, uni(rng), uni(rng), uni(rng));
    if (!b.ok || b.delta) continue;
    ++drawn;
    const double z = std::clamp(double(b.wi.z), -1.0, 1.0), phi = std::atan2(double(b.wi.y), double(b.wi.x)) + kPi;
    const int ti = std::min(kTheta - 1, int((z + 1) / 2 * kTheta)), pi = std::min(kPhi - 1, int(phi / (2 * kPi) * kPhi));
    observed[ti * kPhi + pi] += 1;
  }
  // The density integrated over each cell (z and φ are uniform in solid angle): 8x8 points.
  double pdfTotal = 0;
  for (int ti = 0; ti < kTheta; ++ti)
    for (int pi = 0; pi < kPhi; ++pi) {
      double sum = 0;
      for (int a = 0; a < 8; ++a)
        for (int b = 0; b < 8; ++b) {
          const double z = -1 + 2 * (ti + (a + 0.5) / 8) / kTheta, phi = 2 * kPi * (pi + (b + 0.5) / 8) / kPhi - kPi;
          const double r = std::sqrt(std::max(0.0, 1 - z * z));
          const V3 wi{float(r * std::cos(phi)), float(r * std::sin(phi)), float(z)};
          sum += evalBsdf(s, wi).pdf;
        }
      const double cell = (2.0 / kTheta) * (2 * kPi / kPhi);
      expected[ti * kPhi + pi] = sum / 64 * cell;
      pdfTotal += expected[ti * kPhi + pi];
    }
  // The non-delta share of the density: what the drawn samples are a fraction of.
  for (double& e : expected) e *= samples;
  double chi2 = 0, pooledO = 0, pooledE = 0;
  int dof = -1;
  for (size_t i = 0; i < expected.size(); ++i) {
    if (expected[i] < 5) {
      pooledO += observed[i], pooledE += expected[i];
      continue;
    }
    chi2 += (observed[i] - expected[i]) * (observed[i] - expected[i]) / expected[i];
    ++dof;
  }
  if (pooledE > 5) chi2 += (pooledO - pooledE) * (pooledO - pooledE) / pooledE, ++dof;
  EXPECT_NEAR(drawn, pdfTotal * samples, 5 * std::sqrt(pdfTotal * samples) + 0.002 * samples)
      << "the share of non-delta samples against the density's integral " << pdfTotal;
  // Wilson-Hilferty: (χ²/k)^(1/3) is nearly normal with mean 1 - 2/(9k), variance 2/(9k).
  const double k = std::max(1, dof), zs = (std::cbrt(chi2 / k) - (1 - 2 / (9 * k))) / std::sqrt(2 / (9 * k));
  return 0.5 * std::erfc(zs / std::sqrt(2.0));
}

}  // namespace

TEST(BsdfSampling, EveryLobeDrawsItsDensity) {
  struct Case {
    std::string name;
    MaterialDesc d;
    int side = 0;
    bool thin = false;
  };
  std::vector<Case> cases;
  auto add = [&](std::string name, auto edit, int side = 0, bool thin = false) {
    MaterialDesc d;
    edit(d);
    cases.push_back({std::move(name), d, side, thin});
  };
  add("lambert", [](MaterialDesc& d) { d.specularWeight = 0; });
  add("oren-nayar", [](MaterialDesc& d) { d.specularWeight = 0, d.baseDiffuseRoughness = 0.8; });
  add("dielectric over diffuse", [](MaterialDesc& d) { d.specularRoughness = 0.4; });
  add("rough conductor", [](MaterialDesc& d) { d.baseMetalness = 1, d.specularRoughness = 0.3; });
  add("very rough conductor", [](MaterialDesc& d) { d.baseMetalness = 1, d.specularRoughness = 1; });
  add("rough glass from outside", [](MaterialDesc& d) { d.transmissionWeight = 1, d.specularRoughness = 0.5; });
  add("rough glass from inside", [](MaterialDesc& d) { d.transmissionWeight = 1, d.specularRoughness = 0.5; }, 1);
  add("rough sheet", [](MaterialDesc& d) { d.transmissionWeight = 1, d.specularRoughness = 0.5, d.thinWalled = true; }, 0, true);
  add("rough coat over metal", [](MaterialDesc& d) { d.baseMetalness = 1, d.coatWeight = 1, d.coatRoughness = 0.3, d.specularRoughness = 0.6; });
  add("smooth coat over diffuse", [](MaterialDesc& d) { d.coatWeight = 0.7, d.specularRoughness = 0.7; });
  for (const Case& c : cases)
    for (float mu : {0.25f, 0.8f}) {
      const double p = chiSquareP(lane(c.d, mu, c.side, c.thin));
      EXPECT_GT(p, 1e-3) << c.name << " at cos θo " << mu << ": the samples do not follow the density";
    }
}

TEST(BsdfSampling, WeightsAreValueOverDensity) {
  MaterialDesc d;
  d.baseMetalness = 0.4, d.specularRoughness = 0.35, d.coatWeight = 0.5, d.coatRoughness = 0.2, d.baseDiffuseRoughness = 0.5;
  const SurfaceLane s = lane(d, 0.6f);
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> uni(0, 1);
  for (int k = 0; k < 2000; ++k) {
    const BsdfSample b = sampleBsdf(s, kFrame, uni(rng), uni(rng), uni(rng));
    if (!b.ok || b.delta) continue;
    const BsdfValue f = evalBsdf(s, b.wi);
    ASSERT_NEAR(b.pdf, f.pdf, 1e-5f * f.pdf);
    for (int c = 0; c < 3; ++c) ASSERT_NEAR(b.weight[c], f.fcos[c] / f.pdf, 1e-4f * (1 + b.weight[c]));
  }
}

TEST(BsdfReciprocity, MicrofacetLobesAreReciprocal) {
  // The single-scattering lobes alone (weights 1, no layers, no compensation): reflection
  // f(o, i) = f(i, o); transmission f(o, i) / η_i² = f(i, o) / η_o² in radiance terms,
  // so η² f cosθi / cosθi from one side matches f cosθo / cosθo from the other.
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> uni(-1, 1);
  for (int k = 0; k < 200; ++k) {
    V3 a{uni(rng), uni(rng), std::abs(uni(rng)) + 0.05f}, b{uni(rng), uni(rng), std::abs(uni(rng)) + 0.05f};
    a = normalized(a), b = normalized(b);
    SurfaceLane s{};
    s.n = s.ng = kN;
    s.ks[0] = s.ks[1] = s.ks[2] = 1, s.f0[0] = 0.5f, s.fb[0] = 0.2f, s.km[0] = 1;
    s.alpha = 0.3f, s.eta = 1.5f, s.alphaC = 0, s.etaC = 1.5f, s.ps = 1;
    s.wo = a;
    const BsdfValue ab = evalBsdf(s, b);
    s.wo = b;
    const BsdfValue ba = evalBsdf(s, a);
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(ab.fcos[c] / b.z, ba.fcos[c] / a.z, 1e-4f * (1 + ab.fcos[c] / b.z)) << k;
    // Transmission: a from outside (η = 1.5) into the inside direction -b.
    SurfaceLane t{};
    t.n = t.ng = kN;
    t.kt[0] = 1, t.alpha = 0.4f, t.eta = 1.5f, t.etaC = 1.5f, t.ps = 1;
    t.wo = a;
    const V3 below{b.x, b.y, -b.z};
    const float fo = evalBsdf(t, below).fcos[0] / b.z;  // f(a → -b)
    // From the inside: the viewer at -b facing the inside normal, light from a.
    SurfaceLane u = t;
    u.n = u.ng = V3{0, 0, -1}, u.eta = 1 / 1.5f, u.wo = below;
    const float fi = evalBsdf(u, a).fcos[0] / a.z;  // f(-b → a)
    EXPECT_NEAR(fo * 1.5f * 1.5f, fi, 1e-3f * (1 + fi)) << "transmission " << k;
  }
}

TEST(BsdfFresnel, ExactUnpolarisedFormula) {
  // Against the textbook form in double precision, with total internal reflection.
  for (double eta : {1.33, 1.5, 2.4, 1 / 1.5})
    for (double c = 0.01; c <= 1.0; c += 0.01) {
      const double s2 = (1 - c * c) / (eta * eta);
      double F = 1;
      if (s2 < 1) {
        const double t = std::sqrt(1 - s2), rs = (c - eta * t) / (c + eta * t), rp = (eta * c - t) / (eta * c + t);
        F = 0.5 * (rs * rs + rp * rp);
      }
      EXPECT_NEAR(fresnelDielectric(float(c), float(eta)).F, F, 2e-6) << "eta " << eta << ", cos " << c;
    }
}

namespace {

bool sameBits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

/// Two samples alike in every field, floats bit for bit.
bool sameSample(const BsdfSample& a, const BsdfSample& b) {
  bool same = sameBits(a.wi.x, b.wi.x) && sameBits(a.wi.y, b.wi.y) && sameBits(a.wi.z, b.wi.z);
  for (int c = 0; c < 3; ++c) same = same && sameBits(a.weight[c], b.weight[c]);
  return same && sameBits(a.pdf, b.pdf) && sameBits(a.etaScale, b.etaScale) && a.ok == b.ok && a.delta == b.delta && a.through == b.through;
}

/// A direction on the sphere from two uniform numbers.
V3 sphereDirection(float u, float v) {
  const float z = 1 - 2 * u, r = std::sqrt(std::max(0.0f, 1 - z * z)), phi = 6.2831853f * v;
  return {r * std::cos(phi), r * std::sin(phi), z};
}

}  // namespace

// The integrators evaluate a packet with the fewest lobes its materials have (withLobes,
// sampleDiffuseBsdf): the result must be the full lobe set's, bit for bit, where the
// lobes left out weigh nothing (else frames would depend on a packet's neighbours).
TEST(BsdfVariants, MetalLobeSetGivesTheFullSetsBits) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> uni(0, 1);
  int compared = 0;
  for (double metal : {1.0, 0.6, 0.0})
    for (double rough : {0.05, 0.25, 0.6, 1.0})
      for (double specular : {1.0, 0.0}) {
        MaterialDesc d;
        d.baseMetalness = metal, d.specularRoughness = rough, d.specularWeight = specular;
        d.baseColor = glm::dvec3(1, 0.77, 0.34), d.specularColor = glm::dvec3(1, 0.9, 0.75);
        for (float mu : {0.05f, 0.4f, 0.9f}) {
          const SurfaceLane s = lane(d, mu);
          for (int k = 0; k < 400; ++k) {
            const V3 wi = sphereDirection(uni(rng), uni(rng));
            const BsdfValue a = evalBsdf<kClassicLobes | kLobeMetal>(s, wi), b = evalBsdf<kAllLobes>(s, wi);
            for (int c = 0; c < 3; ++c) ASSERT_TRUE(sameBits(a.fcos[c], b.fcos[c])) << metal << " " << rough << " " << mu << " " << k;
            ASSERT_TRUE(sameBits(a.pdf, b.pdf)) << metal << " " << rough << " " << mu << " " << k;
            ++compared;
          }
        }
      }
  EXPECT_GT(compared, 0);
}

TEST(BsdfVariants, DiffuseSamplingGivesTheFullSamplersBits) {
  std::mt19937 rng(13);
  std::uniform_real_distribution<float> uni(0, 1);
  int covered = 0;
  for (double opacity : {1.0, 0.7, 0.2})
    for (float mu : {0.05f, 0.5f, 0.95f})
      for (int lambert = 0; lambert < 2; ++lambert) {
        MaterialDesc d;
        d.specularWeight = 0, d.baseColor = glm::dvec3(0.75, 0.5, 0.25), d.geometryOpacity = opacity;
        SurfaceLane s = lane(d, mu);
        if (lambert) {  // the decoder's closure of a Lambert material (MaterialTable::kMaterialLambert)
          const MaterialTable t = makeMaterialTable({makeMaterial(d)});
          float rough[3];
          s = lambertClosure(materialLane(t, 0, mu, false), rough);
          s.n = kN, s.ng = kN, s.wo = viewer(mu);
        }
        if (!diffuseSamplingCovers(s)) continue;
        ++covered;
        for (int k = 0; k < 2000; ++k) {
          const float u0 = uni(rng), u1 = uni(rng), u2 = uni(rng);
          ASSERT_TRUE(sameSample(sampleDiffuseBsdf(s, kFrame, u0, u1, u2), sampleBsdf<kLobeDiffuse>(s, kFrame, u0, u1, u2)))
              << opacity << " " << mu << " " << k;
        }
      }
  // Lambert's closure always covers (its chance of the diffuse lobe is 1); a cut-out's
  // split between the lobe and the way through may round under 1, and then the full
  // sampler runs.
  EXPECT_GE(covered, 3);
}

TEST(BsdfVariants, SmoothSamplingGivesTheFullSamplersBits) {
  // Glass (solid and sheet, both sides), a smooth metal, a smooth coat over a diffuse
  // base, a smooth dielectric over a diffuse base, a cut-out of it: sampleBsdf without
  // the microfacet normal where smoothSamplingCovers, bit for bit.
  std::mt19937 rng(17);
  std::uniform_real_distribution<float> uni(0, 1);
  std::vector<MaterialDesc> materials(5);
  materials[0] = clearDielectric(0);
  materials[1].baseMetalness = 1, materials[1].specularRoughness = 0;
  materials[2].specularWeight = 0, materials[2].coatWeight = 1, materials[2].coatRoughness = 0;
  materials[3].specularRoughness = 0;
  materials[4].specularRoughness = 0, materials[4].geometryOpacity = 0.5;
  int covered = 0;
  for (size_t m = 0; m < materials.size(); ++m)
    for (float mu : {0.05f, 0.5f, 0.95f})
      for (int side = 0; side < 2; ++side)
        for (int thin = 0; thin < 2; ++thin) {
          const SurfaceLane s = lane(materials[m], mu, side, thin != 0);
          if (!smoothSamplingCovers(s)) continue;
          ++covered;
          for (int k = 0; k < 2000; ++k) {
            const float u0 = uni(rng), u1 = uni(rng), u2 = uni(rng);
            ASSERT_TRUE(sameSample(sampleBsdf<kAllLobes, true>(s, kFrame, u0, u1, u2), sampleBsdf<kAllLobes>(s, kFrame, u0, u1, u2)))
                << m << " " << mu << " " << side << " " << thin << " " << k;
          }
        }
  EXPECT_GE(covered, 20);
  // A rough lobe is not covered: its sample needs the normal.
  EXPECT_FALSE(smoothSamplingCovers(lane(clearDielectric(0.3), 0.5f)));
}
