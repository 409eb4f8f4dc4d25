// The build's generator of microfacet_tables.cpp (microfacet_tables.h): the directional
// albedos of the single-scattering lobes, integrated from the same definitions the
// kernels evaluate (microfacet.h, and the diffuse lobe's arithmetic of bsdf.h), by
// sampling visible normals on a stratified grid (their estimator has little variance:
// F·G2/G1 per sample). Run once per build, in plain arithmetic, so every machine writes
// the same table. Usage: spindle_microfacet_tables OUT.cpp
#include <cstdio>
#include <string>
#include <vector>

#include "trace/microfacet.h"
#include "trace/microfacet_tables.h"

using namespace spindle;
using namespace spindle::kernel_baseline;

namespace {

constexpr int kGrid = 32;  // kGrid² visible normals per entry

float muAt(int i) { return std::max(static_cast<float>(i) / (kTableMu - 1), 1e-3f); }
float alphaAt(int j) {
  const float r = static_cast<float>(j) / (kTableRough - 1);
  return std::max(r * r, 1e-4f);
}
float iorAt(int k) { return 1 + 2 * static_cast<float>(k) / (kTableEta - 1); }

/// Reflection and transmission albedos at cos θo = mu of a surface of roughness α whose
/// far side has relative index eta (F = 1 throughout when `conductor`).
struct Albedo {
  double reflect = 0, transmit = 0;
};
Albedo integrate(float mu, float alpha, float eta, bool conductor) {
  const V3 wo{std::sqrt(std::max(0.0f, 1 - mu * mu)), 0, mu};
  const float a2 = alpha * alpha, g1 = smithG1(mu, a2);
  Albedo sum;
  for (int a = 0; a < kGrid; ++a)
    for (int b = 0; b < kGrid; ++b) {
      const float u0 = (static_cast<float>(a) + 0.5f) / kGrid, u1 = (static_cast<float>(b) + 0.5f) / kGrid;
      const V3 h = sampleVisibleNormal(wo, alpha, u0, u1);
      const float oh = std::min(std::max(dot(wo, h), 1e-6f), 1.0f);
      const Fresnel fr = fresnelDielectric(oh, eta);
      const float F = conductor ? 1.0f : fr.F;
      const V3 wr = reflectAbout(wo, h);
      if (wr.z > 0) sum.reflect += F * smithG2(mu, wr.z, a2) / g1;
      if (!conductor && fr.F < 1) {
        const V3 wt = refractAbout(wo, h, eta, fr.cosT);
        if (wt.z < 0) sum.transmit += (1 - fr.F) * smithG2(mu, -wt.z, a2) / g1;
      }
    }
  sum.reflect /= kGrid * kGrid, sum.transmit /= kGrid * kGrid;
  return sum;
}

/// The Fujii Oren-Nayar lobe's albedo for a white base (bsdf.h's evalBsdf) at cos θo = mu.
double diffuse(float mu, float sigma) {
  const V3 wo{std::sqrt(std::max(0.0f, 1 - mu * mu)), 0, mu};
  const float A = 1 / (1 + (0.5f - 2 / (3 * kPiF)) * sigma);
  double sum = 0;
  constexpr int n = 64;
  for (int a = 0; a < n; ++a)
    for (int b = 0; b < n; ++b) {
      const float u0 = (static_cast<float>(a) + 0.5f) / n, u1 = (static_cast<float>(b) + 0.5f) / n;
      const float r = std::sqrt(u0);
      const CosSin phi = cosSin2Pi(u1);
      const V3 wi{r * phi.c, r * phi.s, std::sqrt(1 - u0)};
      const float ci = wi.z, s = dot(wi, wo) - ci * mu, t = s > 0 ? std::max(ci, mu) : 1.0f;
      sum += A * (1 + sigma * s / t);  // f·cos / (cos / π)
    }
  return sum / (n * n);
}

/// `decl` = {...}: the values v in nested braces, one level per extent of `dims`.
void table(std::string& out, const char* decl, const std::vector<double>& v, const std::vector<size_t>& dims) {
  size_t next = 0;
  auto emit = [&](auto&& self, size_t level, const std::string& indent) -> void {
    out += "{";
    for (size_t i = 0; i < dims[level]; ++i) {
      if (level + 1 == dims.size()) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%s%.8ef", i ? ", " : "", v[next++]);
        out += buf;
      } else {
        out += "\n" + indent + "  ";
        self(self, level + 1, indent + "  ");
        out += ",";
      }
    }
    out += "}";
  };
  out += decl;
  out += " = ";
  emit(emit, 0, "");
  out += ";\n";
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUT.cpp\n", argv[0]);
    return 2;
  }
  std::vector<double> conductor, dielectric, reflectance, diffuseE, diffuseMean;
  for (int j = 0; j < kTableRough; ++j)
    for (int i = 0; i < kTableMu; ++i) conductor.push_back(integrate(muAt(i), alphaAt(j), 1.5f, true).reflect);
  for (int side = 0; side < 2; ++side)
    for (int k = 0; k < kTableEta; ++k)
      for (int j = 0; j < kTableRough; ++j)
        for (int i = 0; i < kTableMu; ++i) {
          const float eta = side == 0 ? iorAt(k) : 1 / iorAt(k);
          const Albedo e = integrate(muAt(i), alphaAt(j), eta, false);
          dielectric.push_back(e.reflect + e.transmit);
          reflectance.push_back(e.reflect);
        }
  for (int j = 0; j < kTableRough; ++j) {
    const float sigma = static_cast<float>(j) / (kTableRough - 1);
    for (int i = 0; i < kTableMu; ++i) diffuseE.push_back(diffuse(muAt(i), sigma));
    double mean = 0;  // 2∫E(μ)μ dμ, midpoints
    constexpr int m = 64;
    for (int i = 0; i < m; ++i) {
      const float mu = (static_cast<float>(i) + 0.5f) / m;
      mean += 2 * diffuse(mu, sigma) * mu / m;
    }
    diffuseMean.push_back(mean);
  }
  std::string out = "// Generated by spindle_microfacet_tables (renderer/trace/microfacet_tables_gen.cpp): do not edit.\n"
                    "#include \"trace/microfacet_tables.h\"\n\nnamespace spindle {\n\n";
  table(out, "const float kConductorAlbedo[kTableRough][kTableMu]", conductor, {kTableRough, kTableMu});
  table(out, "const float kDielectricAlbedo[2][kTableEta][kTableRough][kTableMu]", dielectric, {2, kTableEta, kTableRough, kTableMu});
  table(out, "const float kDielectricReflectance[2][kTableEta][kTableRough][kTableMu]", reflectance, {2, kTableEta, kTableRough, kTableMu});
  table(out, "const float kDiffuseAlbedo[kTableRough][kTableMu]", diffuseE, {kTableRough, kTableMu});
  table(out, "const float kDiffuseMeanAlbedo[kTableRough]", diffuseMean, {kTableRough});
  out += "\n}  // namespace spindle\n";
  const std::string tmp = std::string(argv[1]) + ".tmp";
  FILE* f = std::fopen(tmp.c_str(), "w");
  if (!f || std::fwrite(out.data(), 1, out.size(), f) != out.size() || std::fclose(f) != 0 || std::rename(tmp.c_str(), argv[1]) != 0) {
    std::perror(argv[1]);
    return 1;
  }
  return 0;
}
