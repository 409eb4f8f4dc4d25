// The decoder's textures (surface_packet.h): texture coordinates on the revolved
// surfaces, the caps and the ground (docs/conventions.md, "Texture coordinates"), the
// lookups (texture_image.h), the closures of textured materials, normal and bump maps.
// Compiled once per instruction set, as the decoder is.
#include "trace/surface_packet.h"

namespace spindle::SPINDLE_KERNEL_NS {

namespace {

SPINDLE_LANE V3 mul(const Mat3& M, V3 v) {
  return {M.m[0][0] * v.x + M.m[1][0] * v.y + M.m[2][0] * v.z, M.m[0][1] * v.x + M.m[1][1] * v.y + M.m[2][1] * v.z,
          M.m[0][2] * v.x + M.m[1][2] * v.y + M.m[2][2] * v.z};
}
SPINDLE_LANE V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }

}  // namespace

void SurfaceDecoder::uvLanes(const RayPacket&, const HitPacket& hits, const DecodeLanes& d, const SurfacePacket& sp, UvLanes& uv) const {
  // The filter's footprint: a pixel's angle (at the image's centre) times the distance,
  // widened where the surface is seen at a slant (the geometric mean of a footprint's
  // axes, as the lookups are isotropic).
  const float spread = 2 * f_.tanHalfFov / static_cast<float>(s_.height);
  // Lane by lane, what each surface's lookup needs of its triangle (the gathers); then the
  // arithmetic over all lanes with selects, so that it vectorises (the same operations
  // as lane by lane: the same bits). kind: 0 none, 1 the ground, 2 a cap, 3 the sweep.
  alignas(64) std::int32_t kind[N], atB[N];
  alignas(64) float bw[N], bu[N], bv[N], corner[3][3][N], vA[N], vB[N], dr[N], dz[N], sweepOf[N], M[3][3][N];
  for (int i = 0; i < N; ++i) {
    kind[i] = sp.hit[i] && d.instOf[i] < 0 ? 1 : 0;
    atB[i] = 0, bu[i] = bv[i] = 0, bw[i] = 1, vA[i] = vB[i] = dr[i] = dz[i] = 0, sweepOf[i] = kTwoPiF;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) corner[r][c][i] = 0, M[r][c][i] = r == c ? 1.0f : 0.0f;
    if (!sp.hit[i] || d.instOf[i] < 0) continue;
    const FrameInstance& fi = f_.instances[static_cast<size_t>(d.instOf[i])];
    const TriangleMesh& mesh = *fi.mesh;
    const unsigned prim = hits.prim[i];
    if (prim >= mesh.triangleUv.size()) continue;
    const glm::uvec3 tri = mesh.triangles[prim];
    const glm::vec3* p[3] = {&mesh.positions[tri.x], &mesh.positions[tri.y], &mesh.positions[tri.z]};
    for (int r = 0; r < 3; ++r) corner[r][0][i] = p[r]->x, corner[r][1][i] = p[r]->y, corner[r][2][i] = p[r]->z;
    bu[i] = hits.u[i], bv[i] = hits.v[i], bw[i] = 1 - bu[i] - bv[i];
    const TriangleUv& t = mesh.triangleUv[prim];
    kind[i] = t.cap ? 2 : 3;
    atB[i] = t.atB, vA[i] = t.vA, vB[i] = t.vB, dr[i] = t.dr, dz[i] = t.dz, sweepOf[i] = mesh.sweep;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) M[r][c][i] = fi.worldFromObject.m[r][c];
  }
  for (int i = 0; i < N; ++i) {
    const float w0 = bw[i], w1 = bu[i], w2 = bv[i];
    const float px = w0 * corner[0][0][i] + w1 * corner[1][0][i] + w2 * corner[2][0][i];
    const float py = w0 * corner[0][1][i] + w1 * corner[1][1][i] + w2 * corner[2][1][i];
    const float pz = w0 * corner[0][2][i] + w1 * corner[1][2][i] + w2 * corner[2][2][i];
    // An end cap: planar (r, z).
    const float r = std::sqrt(px * px + py * py);
    const bool radial = r > 0;
    const float capUx = selectF(radial, px / r, 1.0f), capUy = selectF(radial, py / r, 0.0f);
    // The sweep: the angle in [0, sweep] (a partial sweep's hits just below 0 stay at 0).
    const float sweep = sweepOf[i];
    float phi = atan2Plain(py, px);  // (libm's last bits depend on the CPU)
    phi = selectF(phi < 0, phi + kTwoPiF, phi);
    phi = selectF((sweep < kTwoPiF) & (phi > 0.5f * (sweep + kTwoPiF)), phi - kTwoPiF, phi);
    phi = std::min(std::max(phi, 0.0f), sweep);
    const float along = selectF((atB[i] & 1) != 0, w0, 0.0f) + selectF((atB[i] & 2) != 0, w1, 0.0f) + selectF((atB[i] & 4) != 0, w2, 0.0f);
    const float run = vB[i] - vA[i];
    float turn = phi * (1 / kTwoPiF);
    turn = selectF(turn >= 1, turn - 1, turn);
    const CosSin a = cosSin2Pi(turn);
    const bool bends = run != 0;
    const V3 sweepDv = {selectF(bends, dr[i] * a.c / run, 0.0f), selectF(bends, dr[i] * a.s / run, 0.0f), selectF(bends, dz[i] / run, 1.0f)};
    const bool cap = kind[i] == 2, onObject = kind[i] >= 2, ground = kind[i] == 1;
    const V3 du = {selectF(cap, capUx, -py * sweep), selectF(cap, capUy, px * sweep), 0.0f};
    const V3 dv = {selectF(cap, 0.0f, sweepDv.x), selectF(cap, 0.0f, sweepDv.y), selectF(cap, 1.0f, sweepDv.z)};
    const float objU = selectF(cap, r, phi / sweep), objV = selectF(cap, pz, vA[i] + run * along);
    const Mat3 W = {{{M[0][0][i], M[0][1][i], M[0][2][i]}, {M[1][0][i], M[1][1][i], M[1][2][i]}, {M[2][0][i], M[2][1][i], M[2][2][i]}}};
    const V3 wu = mul(W, du), wv = mul(W, dv);
    const V3 tu = {selectF(onObject, wu.x, 1.0f), selectF(onObject, wu.y, 0.0f), selectF(onObject, wu.z, 0.0f)};
    const V3 tv = {selectF(onObject, wv.x, 0.0f), selectF(onObject, wv.y, 1.0f), selectF(onObject, wv.z, 0.0f)};
    const float u = selectF(ground, sp.px[i], selectF(onObject, objU, 0.0f)), v = selectF(ground, sp.py[i], selectF(onObject, objV, 0.0f));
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
  // bottom-left corner, the image's first row its top. Every lane looks up (the loop
  // stays straight), the lanes outside `mask` keep 0.
  const TextureLevels T = textureLevels((*s_.textures)[static_cast<size_t>(b.image)]);
  alignas(64) float s[N], t[N], dsdx[N], dtdx[N], dsdy[N], dtdy[N], dds[N], ddt[N];
  for (int i = 0; i < N; ++i) {
    const float a = b.su * uv.u[i], c = b.sv * uv.v[i];
    s[i] = b.cosR * a - b.sinR * c + b.ou, t[i] = 1 - (b.sinR * a + b.cosR * c + b.ov);
    const float wu = b.su * uv.du[i], wv = b.sv * uv.dv[i];
    dsdx[i] = wu * b.cosR, dtdx[i] = -(wu * b.sinR), dsdy[i] = -(wv * b.sinR), dtdy[i] = -(wv * b.cosR);
  }
  // One set of loops per wrap mode, channel count and need of derivatives (each
  // vectorises alone). Every lane looks up; those outside `mask` keep 0.
  auto lanes = [&](auto wrap, auto channels, auto derivatives) {
    trilinearLanes<decltype(wrap)::value, decltype(channels)::value, decltype(derivatives)::value>(T, s, t, dsdx, dtdx, dsdy, dtdy, out, dds, ddt);
  };
  auto withChannels = [&](auto wrap, auto derivatives) {
    if (T.channels == 3) lanes(wrap, std::integral_constant<int, 3>{}, derivatives);
    else lanes(wrap, std::integral_constant<int, 1>{}, derivatives);
  };
  auto withWrap = [&](auto derivatives) {
    switch (b.wrap) {
      case TextureWrap::Periodic: return withChannels(std::integral_constant<TextureWrap, TextureWrap::Periodic>{}, derivatives);
      case TextureWrap::Clamp: return withChannels(std::integral_constant<TextureWrap, TextureWrap::Clamp>{}, derivatives);
      case TextureWrap::Black: return withChannels(std::integral_constant<TextureWrap, TextureWrap::Black>{}, derivatives);
      case TextureWrap::Mirror: return withChannels(std::integral_constant<TextureWrap, TextureWrap::Mirror>{}, derivatives);
    }
  };
  if (dhdu) withWrap(std::true_type{});
  else withWrap(std::false_type{});
  for (int i = 0; i < N; ++i) {
    const bool on = ((mask >> i) & 1u) != 0;
    out[0][i] = selectF(on, out[0][i], 0.0f), out[1][i] = selectF(on, out[1][i], 0.0f), out[2][i] = selectF(on, out[2][i], 0.0f);
  }
  if (dhdu)
    for (int i = 0; i < N; ++i) {
      // The chain rule through the placement: ∂s/∂u = su cos, ∂t/∂u = -su sin, ...
      const bool on = ((mask >> i) & 1u) != 0;
      dhdu[i] = selectF(on, dds[i] * (b.su * b.cosR) - ddt[i] * (b.su * b.sinR), 0.0f);
      dhdv[i] = selectF(on, -(dds[i] * (b.sv * b.sinR)) - ddt[i] * (b.sv * b.cosR), 0.0f);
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
    // Every lane (a straight loop), kept where it is the material's and the tilted normal
    // is sound.
    const bool normalMap = maps.normalMap;
    const float strength = maps.strength;
    for (int i = 0; i < N; ++i) {
      const V3 n{sp.nx[i], sp.ny[i], sp.nz[i]}, g{sp.gx[i], sp.gy[i], sp.gz[i]};
      const V3 tu{uv.tu[0][i], uv.tu[1][i], uv.tu[2][i]}, tv{uv.tv[0][i], uv.tv[1][i], uv.tv[2][i]};
      V3 p;
      if (normalMap) {
        // Tangent space, OpenGL's convention: red along +u, green along +v, blue the normal.
        const V3 T = tu - dot(n, tu) * n;
        const V3 Tn = (1 / std::sqrt(dot(T, T))) * T;
        const V3 B = (tv - dot(n, tv) * n) - dot(Tn, tv) * Tn;
        const float x = (2 * value[0][i] - 1) * strength, y = (2 * value[1][i] - 1) * strength, z = 2 * value[2][i] - 1;
        p = (x * Tn + (y / std::sqrt(dot(B, B))) * B) + std::max(z, 0.0f) * n;
      } else {
        // The surface displaced by height · h along n: its tangents gain n · height · ∂h.
        const V3 pu = tu + (strength * dhdu[i]) * n, pv = tv + (strength * dhdv[i]) * n;
        const V3 c = cross(pu, pv);
        p = selectF(dot(cross(tu, tv), n) < 0, -1.0f, 1.0f) * c;
      }
      const float inv = 1 / std::sqrt(dot(p, p));
      p = inv * p;
      // (A degenerate tangent or a normal past the surface's own side: left untilted.)
      const bool finite = finiteF(p.x + p.y + p.z), side = dot(p, g) >= 0.01f;
      const bool keep = (((mine >> i) & 1u) != 0) & finite & side;
      sp.nx[i] = selectF(keep, p.x, n.x), sp.ny[i] = selectF(keep, p.y, n.y), sp.nz[i] = selectF(keep, p.z, n.z);
    }
  }
}

void SurfaceDecoder::texturedClosures(const UvLanes& uv, int k, std::uint32_t mine, const float cosO[N], const std::int32_t at[N],
                                      const float frac[N], int fields, SurfacePacket& __restrict sp) const {
  const MaterialMaps& maps = s_.maps[static_cast<size_t>(k)];
  const Material& mat = s_.materials[static_cast<size_t>(k)];
  std::uint32_t hitMask = 0;
  for (int i = 0; i < N; ++i) hitMask |= static_cast<std::uint32_t>(sp.hit[i] != 0) << i;
  // Every parameter's value per lane: the material's constant, or its texture's value
  // held to the parameter's range.
  const float constant[kParamSlots] = {mat.baseWeight, mat.baseColor.x, mat.baseColor.y, mat.baseColor.z, mat.metalness, mat.diffuseRoughness,
                                       mat.specularWeight, mat.specularColor.x, mat.specularColor.y, mat.specularColor.z, mat.specularRoughness,
                                       mat.ior, mat.transmissionWeight, mat.transmissionColor.x, mat.transmissionColor.y, mat.transmissionColor.z,
                                       mat.coatWeight, mat.coatColor.x, mat.coatColor.y, mat.coatColor.z, mat.coatRoughness, mat.coatIor};
  alignas(64) float val[kParamSlots][N];
  for (int c = 0; c < kParamSlots; ++c)
    for (int i = 0; i < N; ++i) val[c][i] = constant[c];
  bool parts = mat.coat || mat.metal || mat.transmission;
  for (const MaterialMaps::Param& p : maps.params) {
    alignas(64) float out[3][N];
    lookup(p.binding, mine & hitMask, uv, out);
    const int slot = paramSlot(p.param), n = p.binding.color ? 3 : 1;
    const bool ior = p.param == MaterialParam::SpecularIor || p.param == MaterialParam::CoatIor;
    const float lo = ior ? 1.0f : 0.0f, hi = ior ? 3.0f : 1.0f;
    for (int c = 0; c < n; ++c)
      for (int i = 0; i < N; ++i) val[slot + c][i] = std::min(std::max(out[c][i], lo), hi);
    parts |= p.param == MaterialParam::CoatWeight || p.param == MaterialParam::BaseMetalness || p.param == MaterialParam::TransmissionWeight;
  }
  // The albedo curves: the material's at each lane's μo (as materialLanes reads them),
  // computed again from the tables only where a texture drives what they depend on.
  bool specularCurves = false, coatCurves = false, diffuseCurve = false;
  for (const MaterialMaps::Param& p : maps.params) {
    specularCurves |= p.param == MaterialParam::SpecularRoughness || p.param == MaterialParam::SpecularIor;
    coatCurves |= p.param == MaterialParam::CoatRoughness || p.param == MaterialParam::CoatIor;
    diffuseCurve |= p.param == MaterialParam::BaseDiffuseRoughness;
  }
  const float* curves = s_.materialTable.curves.data() + static_cast<size_t>(k) * MaterialTable::kStride;
  alignas(64) float curve[MaterialTable::kCurves][N];
  for (int c = 0; c < MaterialTable::kCurves; ++c) curveLanes(curves + c * kTableMu, at, frac, curve[c]);
  // (In loops of their own, so that the closures' loop below stays one straight line.)
  if (specularCurves)
    for (int i = 0; i < N; ++i) {
      const float sr = val[paramSlot(MaterialParam::SpecularRoughness)][i], ior = val[paramSlot(MaterialParam::SpecularIor)][i];
      const int side = sp.inside[i] != 0 ? 1 : 0;
      const float rt = dielectricTable(kDielectricAlbedo, side, cosO[i], sr, ior);
      const float e = dielectricTable(kDielectricReflectance, side, cosO[i], sr, ior) / rt;
      curve[MaterialTable::kSpecularComp][i] = curve[MaterialTable::kSpecularCompInside][i] = 1 / rt;
      curve[MaterialTable::kSpecularReflect][i] = curve[MaterialTable::kSpecularReflectInside][i] = e;
      curve[MaterialTable::kConductorE][i] = conductorAlbedo(cosO[i], sr);
    }
  if (coatCurves)
    for (int i = 0; i < N; ++i) {
      const float cr = val[paramSlot(MaterialParam::CoatRoughness)][i], ior = val[paramSlot(MaterialParam::CoatIor)][i];
      const float rc = dielectricTable(kDielectricAlbedo, 0, cosO[i], cr, ior);
      curve[MaterialTable::kCoatComp][i] = 1 / rc, curve[MaterialTable::kCoatReflect][i] = dielectricTable(kDielectricReflectance, 0, cosO[i], cr, ior) / rc;
    }
  alignas(64) float diffuseMean[N];
  for (int i = 0; i < N; ++i) diffuseMean[i] = mat.diffuseMeanE;
  if (diffuseCurve)
    for (int i = 0; i < N; ++i) {
      const float dr = val[paramSlot(MaterialParam::BaseDiffuseRoughness)][i];
      diffuseMean[i] = diffuseMeanAlbedo(dr), curve[MaterialTable::kDiffuseE][i] = diffuseAlbedo(cosO[i], dr);
    }
  const MaterialLane constants = s_.materialTable.lanes[static_cast<size_t>(k)];
  // A diffuse base alone (no specular, coat, metal or glass, Lambert, whatever the maps
  // say): Lambert's closure of each lane's albedo, as an untextured one's.
  bool lambert = !parts && !(mat.specularWeight > 0) && mat.diffuseRoughness == 0 && mat.opacity == 1;
  for (const MaterialMaps::Param& p : maps.params)
    lambert &= p.param != MaterialParam::SpecularWeight && p.param != MaterialParam::BaseDiffuseRoughness;
  if (lambert) {
    withClosureFields(fields, [&](auto kFields) SPINDLE_LANE_LAMBDA {
      for (int i = 0; i < N; ++i) {
        MaterialLane m = constants;
        const float bw = val[paramSlot(MaterialParam::BaseWeight)][i];
        for (int c = 0; c < 3; ++c) m.base[c] = bw * val[paramSlot(MaterialParam::BaseColor) + c][i];
        float rough[3];
        SurfaceLane c = lambertClosure(m, rough);
        c.thin = (sp.thin[i] != 0) | (m.thinWalled != 0);
        storeClosure<false, decltype(kFields)::value>(((mine >> i) & 1u) != 0, c, rough, i, sp);
      }
    });
    return;
  }
  auto closures = [&](auto kParts, auto kFields) SPINDLE_LANE_LAMBDA {
    for (int i = 0; i < N; ++i) {
      MaterialLane m = constants;
      const float bw = val[paramSlot(MaterialParam::BaseWeight)][i];
      for (int c = 0; c < 3; ++c) {
        m.base[c] = bw * val[paramSlot(MaterialParam::BaseColor) + c][i];
        m.specularColor[c] = val[paramSlot(MaterialParam::SpecularColor) + c][i];
        m.transmissionColor[c] = val[paramSlot(MaterialParam::TransmissionColor) + c][i];
        m.coatColor[c] = val[paramSlot(MaterialParam::CoatColor) + c][i];
        m.conductorB[c] = conductorB(m.base[c], m.specularColor[c]);
      }
      m.metalness = val[paramSlot(MaterialParam::BaseMetalness)][i];
      m.diffuseRoughness = val[paramSlot(MaterialParam::BaseDiffuseRoughness)][i];
      m.specularWeight = val[paramSlot(MaterialParam::SpecularWeight)][i];
      const float sr = val[paramSlot(MaterialParam::SpecularRoughness)][i];
      m.ior = val[paramSlot(MaterialParam::SpecularIor)][i];
      m.transmissionWeight = val[paramSlot(MaterialParam::TransmissionWeight)][i];
      m.coatWeight = val[paramSlot(MaterialParam::CoatWeight)][i];
      const float cr = val[paramSlot(MaterialParam::CoatRoughness)][i];
      m.coatIor = val[paramSlot(MaterialParam::CoatIor)][i];
      // What the values give: α, rough or sharp, the lobes' albedo curves at this lane's μo.
      m.specularAlpha = sr * sr, m.coatAlpha = cr * cr;
      m.roughSpecular = selectF(m.specularAlpha >= kSmoothAlpha, 1.0f, 0.0f), m.roughCoat = selectF(m.coatAlpha >= kSmoothAlpha, 1.0f, 0.0f);
      const bool inside = sp.inside[i] != 0, thin = (sp.thin[i] != 0) | (m.thinWalled != 0);
      const float mu = cosO[i];
      m.eSpecular = selectF(inside, curve[MaterialTable::kSpecularReflectInside][i], curve[MaterialTable::kSpecularReflect][i]);
      m.compSpecular = selectF(inside, curve[MaterialTable::kSpecularCompInside][i], curve[MaterialTable::kSpecularComp][i]);
      m.eCoat = curve[MaterialTable::kCoatReflect][i], m.compCoat = curve[MaterialTable::kCoatComp][i];
      m.eConductor = curve[MaterialTable::kConductorE][i], m.eDiffuse = curve[MaterialTable::kDiffuseE][i];
      m.diffuseMeanE = diffuseMean[i];
      float rough[3];
      const SurfaceLane c = setupClosure<decltype(kParts)::value>(m, mu, inside, thin, rough);
      storeClosure<false, decltype(kFields)::value>(((mine >> i) & 1u) != 0, c, rough, i, sp);
    }
  };
  // (Without the parts no value of the material can have: the cheaper closure. A lean
  // packet has none of them.)
  if (parts) closures(std::integral_constant<unsigned, kAllLobes>{}, std::integral_constant<int, kFieldsFull>{});
  else withClosureFields(fields, [&](auto kFields) SPINDLE_LANE_LAMBDA { closures(std::integral_constant<unsigned, 0>{}, kFields); });
}

}  // namespace spindle::SPINDLE_KERNEL_NS
