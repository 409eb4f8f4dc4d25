// The decoder's textures (surface_packet.h): texture coordinates on the revolved
// surfaces, the caps and the ground (docs/conventions.md, "Texture coordinates"), the
// lookups, the closures of textured materials, normal and bump maps. Compiled once per
// instruction set, as the decoder is; the lookups are the image module's (one build for
// all), so every kernel gets the same values.
#include "trace/surface_packet.h"

namespace spindle::SPINDLE_KERNEL_NS {

namespace {

SPINDLE_LANE V3 mul(const Mat3& M, V3 v) {
  return {M.m[0][0] * v.x + M.m[1][0] * v.y + M.m[2][0] * v.z, M.m[0][1] * v.x + M.m[1][1] * v.y + M.m[2][1] * v.z,
          M.m[0][2] * v.x + M.m[1][2] * v.y + M.m[2][2] * v.z};
}
SPINDLE_LANE V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
SPINDLE_LANE float clamp01(float x) { return std::min(std::max(x, 0.0f), 1.0f); }

/// sRGB's curve to linear light, in the kernels' own pow (the same bits everywhere).
SPINDLE_LANE float srgbDecode(float e) {
  e = clamp01(e);
  return e <= 0.04045f ? e * (1 / 12.92f) : powPlain((e + 0.055f) * (1 / 1.055f), 2.4f);
}

}  // namespace

void SurfaceDecoder::uvLanes(const RayPacket&, const HitPacket& hits, const DecodeLanes& d, const SurfacePacket& sp, UvLanes& uv) const {
  // The filter's footprint: a pixel's angle (at the image's centre) times the distance,
  // widened where the surface is seen at a slant (the geometric mean of a footprint's
  // axes, as the lookups are isotropic).
  const float spread = 2 * f_.tanHalfFov / static_cast<float>(s_.height);
  for (int i = 0; i < N; ++i) {
    V3 tu{1, 0, 0}, tv{0, 1, 0};
    float u = 0, v = 0;
    if (sp.hit[i] && d.instOf[i] < 0) {  // the ground: (u, v) = world (x, y)
      u = sp.px[i], v = sp.py[i];
    } else if (sp.hit[i]) {
      const FrameInstance& fi = f_.instances[static_cast<size_t>(d.instOf[i])];
      const TriangleMesh& mesh = *fi.mesh;
      const unsigned prim = hits.prim[i];
      if (prim < mesh.triangleUv.size()) {
        const glm::uvec3 tri = mesh.triangles[prim];
        const glm::vec3 &a = mesh.positions[tri.x], &b = mesh.positions[tri.y], &c = mesh.positions[tri.z];
        const float bu = hits.u[i], bv = hits.v[i], bw = 1 - bu - bv;
        const float px = bw * a.x + bu * b.x + bv * c.x, py = bw * a.y + bu * b.y + bv * c.y, pz = bw * a.z + bu * b.z + bv * c.z;
        const TriangleUv& t = mesh.triangleUv[prim];
        V3 du{1, 0, 0}, dv{0, 0, 1};
        if (t.cap) {  // an end cap: planar (r, z)
          const float r = std::sqrt(px * px + py * py);
          u = r, v = pz;
          if (r > 0) du = {px / r, py / r, 0};
        } else {
          // The sweep angle in [0, sweep]: a partial sweep's hits just below 0 stay at 0.
          const float sweep = mesh.sweep;
          float phi = atan2Plain(py, px);  // (libm's last bits depend on the CPU)
          phi = phi < 0 ? phi + kTwoPiF : phi;
          if (sweep < kTwoPiF && phi > 0.5f * (sweep + kTwoPiF)) phi -= kTwoPiF;
          phi = std::min(std::max(phi, 0.0f), sweep);
          u = phi / sweep;
          const float along = ((t.atB & 1) ? bw : 0.0f) + ((t.atB & 2) ? bu : 0.0f) + ((t.atB & 4) ? bv : 0.0f);
          v = t.vA + (t.vB - t.vA) * along;
          du = {-py * sweep, px * sweep, 0};
          const float run = t.vB - t.vA;
          if (run != 0) {
            float turn = phi * (1 / kTwoPiF);
            turn = turn >= 1 ? turn - 1 : turn;
            const CosSin a = cosSin2Pi(turn);
            dv = {t.dr * a.c / run, t.dr * a.s / run, t.dz / run};
          }
        }
        tu = mul(fi.worldFromObject, du), tv = mul(fi.worldFromObject, dv);
      }
    }
    const float cosT = std::abs(sp.nx[i] * sp.wx[i] + sp.ny[i] * sp.wy[i] + sp.nz[i] * sp.wz[i]);
    const float width = spread * (sp.hit[i] ? sp.t[i] : 0.0f) / std::sqrt(std::max(cosT, 0.0625f));
    const float lu = std::sqrt(dot(tu, tu)), lv = std::sqrt(dot(tv, tv));
    uv.u[i] = u, uv.v[i] = v;
    uv.du[i] = width / std::max(lu, 1e-20f), uv.dv[i] = width / std::max(lv, 1e-20f);
    uv.tu[0][i] = tu.x, uv.tu[1][i] = tu.y, uv.tu[2][i] = tu.z;
    uv.tv[0][i] = tv.x, uv.tv[1][i] = tv.y, uv.tv[2][i] = tv.z;
  }
}

void SurfaceDecoder::lookup(const TextureBinding& b, std::uint32_t mask, const UvLanes& uv, float (&out)[3][N], float* dhdu,
                            float* dhdv) const {
  // (s, t) = R · (su u, sv v) + offset, t flipped: the texture's (0, 0) is its
  // bottom-left corner, OpenImageIO's its top-left.
  alignas(64) float s[N], t[N], dsdx[N], dtdx[N], dsdy[N], dtdy[N], res[3 * N], dds[3 * N], ddt[3 * N];
  for (int i = 0; i < N; ++i) {
    const float a = b.su * uv.u[i], c = b.sv * uv.v[i];
    s[i] = b.cosR * a - b.sinR * c + b.ou;
    t[i] = 1 - (b.sinR * a + b.cosR * c + b.ov);
    const float wu = b.su * uv.du[i], wv = b.sv * uv.dv[i];
    dsdx[i] = wu * b.cosR, dtdx[i] = -(wu * b.sinR);
    dsdy[i] = -(wv * b.sinR), dtdy[i] = -(wv * b.cosR);
  }
  for (int i = 0; i < 3 * N; ++i) res[i] = 0, dds[i] = 0, ddt[i] = 0;
  const bool derivatives = dhdu != nullptr;
  lookupTexture(*s_.textures, b, mask, s, t, dsdx, dtdx, dsdy, dtdy, res, derivatives ? dds : nullptr, derivatives ? ddt : nullptr);
  for (int c = 0; c < 3; ++c) {
    const float* r = res + (b.channels == 3 ? c : 0) * N;
    for (int i = 0; i < N; ++i) out[c][i] = b.srgb ? srgbDecode(r[i]) : r[i];
  }
  if (derivatives)
    for (int i = 0; i < N; ++i) {
      // The chain rule through the placement: ∂s/∂u = su cos, ∂t/∂u = -su sin, ...
      dhdu[i] = dds[i] * (b.su * b.cosR) - ddt[i] * (b.su * b.sinR);
      dhdv[i] = -(dds[i] * (b.sv * b.sinR)) - ddt[i] * (b.sv * b.cosR);
    }
}

void SurfaceDecoder::surfaceMapLanes(const UvLanes& uv, const std::int32_t mat[N], SurfacePacket& __restrict sp) const {
  std::uint32_t left = 0;
  for (int i = 0; i < N; ++i)
    left |= static_cast<std::uint32_t>(sp.hit[i] != 0 && (s_.materialTable.bits[static_cast<size_t>(mat[i])] & MaterialTable::kMaterialSurfaceMap) != 0) << i;
  while (left != 0) {
    const std::int32_t k = mat[__builtin_ctz(left)];
    std::uint32_t mine = 0;
    for (int i = 0; i < N; ++i) mine |= static_cast<std::uint32_t>(mat[i] == k) << i;
    mine &= left;
    left &= ~mine;
    const MaterialMaps& maps = s_.maps[static_cast<size_t>(k)];
    alignas(64) float value[3][N], dhdu[N], dhdv[N];
    if (maps.normalMap) lookup(maps.surface, mine, uv, value);
    else lookup(maps.surface, mine, uv, value, dhdu, dhdv);
    for (int i = 0; i < N; ++i) {
      if (((mine >> i) & 1u) == 0) continue;
      const V3 n{sp.nx[i], sp.ny[i], sp.nz[i]}, g{sp.gx[i], sp.gy[i], sp.gz[i]};
      const V3 tu{uv.tu[0][i], uv.tu[1][i], uv.tu[2][i]}, tv{uv.tv[0][i], uv.tv[1][i], uv.tv[2][i]};
      V3 p = n;
      if (maps.normalMap) {
        // Tangent space, OpenGL's convention: red along +u, green along +v, blue the normal.
        const V3 T = tu - dot(n, tu) * n;
        const float lt = std::sqrt(dot(T, T));
        if (!(lt > 0)) continue;
        const V3 Tn = (1 / lt) * T;
        const V3 B = (tv - dot(n, tv) * n) - dot(Tn, tv) * Tn;
        const float lb = std::sqrt(dot(B, B));
        if (!(lb > 0)) continue;
        const float x = (2 * value[0][i] - 1) * maps.strength, y = (2 * value[1][i] - 1) * maps.strength, z = 2 * value[2][i] - 1;
        p = (x * Tn + (y / lb) * B) + std::max(z, 0.0f) * n;
      } else {
        // The surface displaced by height · h along n: its tangents gain n · height · ∂h.
        const V3 pu = tu + (maps.strength * dhdu[i]) * n, pv = tv + (maps.strength * dhdv[i]) * n;
        p = cross(pu, pv);
        if (dot(cross(tu, tv), n) < 0) p = -1.0f * p;
      }
      const float lp = std::sqrt(dot(p, p));
      if (!(lp > 0) || !finiteF(lp)) continue;
      p = (1 / lp) * p;
      if (dot(p, g) < 0.01f) continue;  // (a normal past the surface's own side: left unperturbed)
      sp.nx[i] = p.x, sp.ny[i] = p.y, sp.nz[i] = p.z;
    }
  }
}

void SurfaceDecoder::texturedClosures(const UvLanes& uv, int k, std::uint32_t mine, const float cosO[N], SurfacePacket& __restrict sp) const {
  const MaterialMaps& maps = s_.maps[static_cast<size_t>(k)];
  const Material& mat = s_.materials[static_cast<size_t>(k)];
  std::uint32_t hitMask = 0;
  for (int i = 0; i < N; ++i) hitMask |= static_cast<std::uint32_t>(sp.hit[i] != 0) << i;
  alignas(64) float val[kParamSlots][N];
  std::uint32_t has = 0;
  for (const MaterialMaps::Param& p : maps.params) {
    alignas(64) float out[3][N];
    lookup(p.binding, mine & hitMask, uv, out);
    const int slot = paramSlot(p.param), n = p.binding.color ? 3 : 1;
    for (int c = 0; c < n; ++c)
      for (int i = 0; i < N; ++i) val[slot + c][i] = out[c][i];
    has |= 1u << static_cast<int>(p.param);
  }
  auto on = [&](MaterialParam p) { return ((has >> static_cast<int>(p)) & 1u) != 0; };
  auto scalar = [&](MaterialParam p, float constant, int i) { return on(p) ? clamp01(val[paramSlot(p)][i]) : constant; };
  auto color = [&](MaterialParam p, const glm::vec3& constant, int i, int c) { return on(p) ? clamp01(val[paramSlot(p) + c][i]) : constant[c]; };
  auto ior = [&](MaterialParam p, float constant, int i) { return on(p) ? std::min(3.0f, std::max(1.0f, val[paramSlot(p)][i])) : constant; };
  const MaterialLane constants = materialLane(s_.materialTable, k, 0, false);
  for (int i = 0; i < N; ++i) {
    if (((mine >> i) & 1u) == 0) continue;
    MaterialLane m = constants;
    const float bw = scalar(MaterialParam::BaseWeight, mat.baseWeight, i);
    for (int c = 0; c < 3; ++c) {
      m.base[c] = bw * color(MaterialParam::BaseColor, mat.baseColor, i, c);
      m.specularColor[c] = color(MaterialParam::SpecularColor, mat.specularColor, i, c);
      m.transmissionColor[c] = color(MaterialParam::TransmissionColor, mat.transmissionColor, i, c);
      m.coatColor[c] = color(MaterialParam::CoatColor, mat.coatColor, i, c);
      m.conductorB[c] = conductorB(m.base[c], m.specularColor[c]);
    }
    m.metalness = scalar(MaterialParam::BaseMetalness, mat.metalness, i);
    m.diffuseRoughness = scalar(MaterialParam::BaseDiffuseRoughness, mat.diffuseRoughness, i);
    m.specularWeight = scalar(MaterialParam::SpecularWeight, mat.specularWeight, i);
    const float sr = scalar(MaterialParam::SpecularRoughness, mat.specularRoughness, i);
    m.ior = ior(MaterialParam::SpecularIor, mat.ior, i);
    m.transmissionWeight = scalar(MaterialParam::TransmissionWeight, mat.transmissionWeight, i);
    m.coatWeight = scalar(MaterialParam::CoatWeight, mat.coatWeight, i);
    const float cr = scalar(MaterialParam::CoatRoughness, mat.coatRoughness, i);
    m.coatIor = ior(MaterialParam::CoatIor, mat.coatIor, i);
    // What the values give: α, rough or sharp, the lobes' albedo curves at this lane's μo.
    m.specularAlpha = sr * sr, m.coatAlpha = cr * cr;
    m.roughSpecular = m.specularAlpha >= kSmoothAlpha ? 1.0f : 0.0f, m.roughCoat = m.coatAlpha >= kSmoothAlpha ? 1.0f : 0.0f;
    m.diffuseMeanE = diffuseMeanAlbedo(m.diffuseRoughness);
    const bool inside = sp.inside[i] != 0, thin = (sp.thin[i] != 0) | (m.thinWalled != 0);
    const float mu = cosO[i];
    const int side = inside ? 1 : 0;
    const float rt = dielectricTable(kDielectricAlbedo, side, mu, sr, m.ior);
    m.compSpecular = 1 / rt, m.eSpecular = dielectricTable(kDielectricReflectance, side, mu, sr, m.ior) / rt;
    const float rc = dielectricTable(kDielectricAlbedo, 0, mu, cr, m.coatIor);
    m.compCoat = 1 / rc, m.eCoat = dielectricTable(kDielectricReflectance, 0, mu, cr, m.coatIor) / rc;
    m.eConductor = conductorAlbedo(mu, sr), m.eDiffuse = diffuseAlbedo(mu, m.diffuseRoughness);
    float rough[3];
    const SurfaceLane c = setupClosure<kAllLobes>(m, mu, inside, thin, rough);
    storeClosure<true>(true, c, rough, i, sp);
  }
}

}  // namespace spindle::SPINDLE_KERNEL_NS
