// Decoding Embree's hits into surfaces for shading (surface_packet.h). Compiled once per
// instruction set, as the integrators are.
#include <algorithm>
#include <cstring>
#include <type_traits>

#include "trace/surface_packet.h"

namespace spindle::SPINDLE_KERNEL_NS {

namespace {

/// Where `sel`, lane i becomes the object's: its geometric and shading normals through
/// M (lane_math.h's M · v: glm's mat3 * vec3, operation for operation), its id and its
/// material. Inlined into the lane loops, which GCC then vectorises.
SPINDLE_LANE void takeLane(int i, bool sel, const Mat3& M, const HitPacket& hits, const float* nox,
                                            const float* noy, const float* noz, float (&gw)[3][N], float (&nw)[3][N],
                                            float* objId, std::int32_t* objMat, std::int32_t* objSolid, float objectId,
                                            std::int32_t material, std::int32_t solid) {
  const std::int32_t selMask = -static_cast<std::int32_t>(sel);
  const V3 g = M * V3{hits.ngx[i], hits.ngy[i], hits.ngz[i]}, n = M * V3{nox[i], noy[i], noz[i]};
  gw[0][i] = sel ? g.x : gw[0][i], gw[1][i] = sel ? g.y : gw[1][i], gw[2][i] = sel ? g.z : gw[2][i];
  nw[0][i] = sel ? n.x : nw[0][i], nw[1][i] = sel ? n.y : nw[1][i], nw[2][i] = sel ? n.z : nw[2][i];
  objId[i] = sel ? objectId : objId[i];
  objMat[i] = (material & selMask) | (objMat[i] & ~selMask);
  objSolid[i] = (solid & selMask) | (objSolid[i] & ~selMask);
}

/// The parity of floor(x), branch-free and without a libm call (baseline x86-64 has no
/// roundss), in 32-bit lanes so that it vectorises. Beyond ±2^30 floats are even
/// integers, so the clamp changes no result and keeps the conversion in range; a NaN
/// (an inactive lane's) is clamped too, as the conversion of a NaN is undefined in C++.
inline int floorParity(float x) {
  x = x > -1073741824.0f ? x : -1073741824.0f;  // maxps: NaN gives the bound
  x = x < 1073741824.0f ? x : 1073741824.0f;
  const int i = static_cast<int>(x);
  return (i - (static_cast<float>(i) > x ? 1 : 0)) & 1;
}

}  // namespace

int SurfaceDecoder::gatherNormals(const RayPacket& rays, const HitPacket& hits, DecodeLanes& __restrict d) const {
  // Lane by lane, the interpolated shading normal in object space; note the
  // distinct instances hit (a packet covers 4x4 pixels: usually one or two).
  std::int32_t anyObject = 0;
  for (int i = 0; i < N; ++i) {
    const unsigned inst = hits.instance[i];
    const std::int32_t obj = (rays.valid[i] != 0) & (inst != kNoHit) & (inst != kGroundHit);
    d.instOf[i] = obj ? static_cast<std::int32_t>(inst) : -1;
    d.nox[i] = d.noy[i] = 0, d.noz[i] = 1;
    anyObject |= obj;
  }
  int distinctCount = 0;
  for (int i = 0; anyObject && i < N; ++i) {  // (none in a packet of ground and sky)
    if (d.instOf[i] < 0) continue;
    const unsigned inst = hits.instance[i];
    const TriangleMesh& mesh = *f_.instances[inst].mesh;
    const glm::uvec3 ni = mesh.normalIndices[hits.prim[i]];
    const glm::vec3 &a = mesh.normals[ni.x], &b = mesh.normals[ni.y], &c = mesh.normals[ni.z];
    const float u = hits.u[i], v = hits.v[i], w = 1 - u - v;
    d.nox[i] = w * a.x + u * b.x + v * c.x;
    d.noy[i] = w * a.y + u * b.y + v * c.y;
    d.noz[i] = w * a.z + u * b.z + v * c.z;
    if (distinctCount == 0 || d.distinct[distinctCount - 1] != d.instOf[i]) {
      bool seen = false;
      for (int k = 0; k < distinctCount; ++k) seen |= d.distinct[k] == d.instOf[i];
      if (!seen) d.distinct[distinctCount++] = d.instOf[i];
    }
  }
  return distinctCount;
}

void SurfaceDecoder::objectLanes(const RayPacket& rays, const HitPacket& hits, int distinctCount, DecodeLanes& __restrict d) const {
  // Per distinct instance, over all lanes with selects: object-space normals to world
  // space (glm's mat3 * vec3, operation for operation), the material and the id.
  for (int i = 0; i < N; ++i) d.objId[i] = 0, d.objMat[i] = 0, d.objSolid[i] = 0;
  if (distinctCount > 0)  // (the normals are read only when the packet has objects)
    for (int i = 0; i < N; ++i) d.gw[0][i] = d.gw[1][i] = d.nw[0][i] = d.nw[1][i] = 0, d.gw[2][i] = d.nw[2][i] = 1;
  for (int k = 0; k < distinctCount; ++k) {
    const FrameInstance& fi = f_.instances[static_cast<size_t>(d.distinct[k])];
    const Mat3 M3 = fi.normalFromObject;  // (a copy: through the reference, the takeLane loop stayed scalar)
    const std::int32_t id = d.distinct[k], material = fi.material, solid = fi.solid;
    const float objectId = fi.id;
    if (fi.motion >= 0) {
      movingLanes(rays, hits, fi, id, d);
      continue;
    }
    for (int i = 0; i < N; ++i) takeLane(i, d.instOf[i] == id, M3, hits, d.nox, d.noy, d.noz, d.gw, d.nw, d.objId, d.objMat, d.objSolid, objectId, material, solid);
  }
}

void SurfaceDecoder::movingLanes(const RayPacket& rays, const HitPacket& hits, const FrameInstance& fi, std::int32_t id,
                                 DecodeLanes& __restrict d) const {
  // Moving in the shutter: each lane's normals at its ray's time, through the normal
  // matrix R(q(t)) · S(t)⁻¹ interpolated as Embree interpolates the transform (SLERP on
  // the short arc, linear scale). Each lane finds its step; then per step (usually
  // one), over all lanes with selects.
  const MovingInstance& motion = f_.motions[static_cast<size_t>(fi.motion)];
  const int n = static_cast<int>(motion.steps.size()) - 1;
  const float t0 = motion.start, span = motion.end - motion.start, fn = static_cast<float>(n);
  alignas(64) float fr[N], wa[N], wb[N];
  alignas(64) std::int32_t stepOf[N];  // -1: not this instance's lane
  for (int i = 0; i < N; ++i) {
    float x = (rays.time[i] - t0) / span * fn;
    x = x > 0 ? (x < fn ? x : fn) : 0.0f;  // (a NaN gives 0)
    const std::int32_t k = std::min(static_cast<std::int32_t>(x), n - 1);
    fr[i] = x - static_cast<float>(k);
    wa[i] = 1 - fr[i], wb[i] = fr[i];  // the SLERP's weights on an arc short enough to be linear
    stepOf[i] = d.instOf[i] == id ? k : -1;
  }
  for (int k = 0; k < n; ++k) {
    std::int32_t here = 0;
    for (int i = 0; i < N; ++i) here |= stepOf[i] == k;
    if (!here) continue;
    const MotionStep& a = motion.steps[static_cast<size_t>(k)];
    const MotionStep& b = motion.steps[static_cast<size_t>(k + 1)];
    const SlerpArc& arc = motion.arcs[static_cast<size_t>(k)];  // its angle once per frame (slerpArc)
    if (!arc.linear)  // libm's sin, lane by lane: a vector sin would round otherwise
      for (int i = 0; i < N; ++i)
        if (stepOf[i] == k)
          wa[i] = std::sin((1 - fr[i]) * arc.theta) / arc.sinTheta, wb[i] = std::sin(fr[i] * arc.theta) / arc.sinTheta;
    const float a0 = a.rotation.w, a1 = a.rotation.x, a2 = a.rotation.y, a3 = a.rotation.z;
    const float b0 = arc.to.w, b1 = arc.to.x, b2 = arc.to.y, b3 = arc.to.z;
    const float asx = a.scale.x, asy = a.scale.y, asz = a.scale.z;
    const float dsx = b.scale.x - a.scale.x, dsy = b.scale.y - a.scale.y, dsz = b.scale.z - a.scale.z;
    for (int i = 0; i < N; ++i) {
      const float f = fr[i], ua = wa[i], ub = wb[i];
      float qw = a0 * ua + b0 * ub, qx = a1 * ua + b1 * ub, qy = a2 * ua + b2 * ub, qz = a3 * ua + b3 * ub;
      const float len = 1.0f / std::sqrt(qw * qw + qx * qx + qy * qy + qz * qz);
      qw *= len, qx *= len, qy *= len, qz *= len;
      const float sx = asx + dsx * f, sy = asy + dsy * f, sz = asz + dsz * f;
      // The rotation matrix of q (glm's mat3_cast), its columns divided by the scale.
      const float xx = qx * qx, yy = qy * qy, zz = qz * qz, xz = qx * qz, xy = qx * qy, yz = qy * qz;
      const float wx = qw * qx, wy = qw * qy, wz = qw * qz;
      const Mat3 R = {{{(1 - 2 * (yy + zz)) / sx, 2 * (xy + wz) / sx, 2 * (xz - wy) / sx},
                       {2 * (xy - wz) / sy, (1 - 2 * (xx + zz)) / sy, 2 * (yz + wx) / sy},
                       {2 * (xz + wy) / sz, 2 * (yz - wx) / sz, (1 - 2 * (xx + yy)) / sz}}};
      takeLane(i, stepOf[i] == k, R, hits, d.nox, d.noy, d.noz, d.gw, d.nw, d.objId, d.objMat, d.objSolid, fi.id, fi.material, fi.solid);
    }
  }
}

namespace {

SPINDLE_LANE float cosOut(const SurfacePacket& sp, int i) {
  return std::min(std::max(sp.nx[i] * sp.wx[i] + sp.ny[i] * sp.wy[i] + sp.nz[i] * sp.wz[i], 0.0f), 1.0f);
}

}  // namespace

namespace {

/// f(std::integral_constant<unsigned, P>{}) for P the parts of setupClosure a material
/// has (kLobeMetal, kLobeTransmission, kLobeCoat: those of weight above 0); a part left
/// out weighs 0, and setupClosure gives the same bits without its arithmetic.
template <class F>
SPINDLE_LANE void withParts(const MaterialLane& m, F&& f) {
  const unsigned parts = (m.metalness > 0 ? unsigned{kLobeMetal} : 0u) | (m.transmissionWeight > 0 ? unsigned{kLobeTransmission} : 0u) |
                         (m.coatWeight > 0 ? unsigned{kLobeCoat} : 0u);
  switch (parts) {
    case kLobeMetal: return f(std::integral_constant<unsigned, kLobeMetal>{});
    case kLobeTransmission: return f(std::integral_constant<unsigned, kLobeTransmission>{});
    case kLobeCoat: return f(std::integral_constant<unsigned, kLobeCoat>{});
    default: return f(std::integral_constant<unsigned, kLobeMetal | kLobeTransmission | kLobeCoat>{});
  }
}

}  // namespace

template <bool kAll, int kFields>
SPINDLE_HOT __attribute__((noinline)) void SurfaceDecoder::lambertLanes(int k, const ClosureLanes& __restrict c, SurfacePacket& __restrict sp) const {
  const MaterialLane& constants = s_.materialTable.lanes[static_cast<size_t>(k)];  // (a reference: a copy measured slower here)
  float rough[3];
  const SurfaceLane closure = lambertClosure(constants, rough);
  const bool thinMaterial = constants.thinWalled != 0;  // (read once: through the reference, it might be a store's)
  for (int i = 0; i < N; ++i) {
    SurfaceLane l = closure;
    l.thin = (c.thinOf[i] != 0) | thinMaterial;
    storeClosure<kAll, kFields>(kAll || c.of[i] == k, l, rough, i, sp);
  }
}

template <unsigned kParts, bool kAll, int kFields>
SPINDLE_HOT __attribute__((noinline)) void SurfaceDecoder::closureLanes(int k, std::uint32_t mine, const ClosureLanes& __restrict c,
                                                            SurfacePacket& __restrict sp) const {
  // The curves it needs looked up (the others 1), then setupClosure over the lanes.
  const MaterialTable& table = s_.materialTable;
  const MaterialLane constants = table.lanes[static_cast<size_t>(k)];  // (a copy: through a reference its loads might alias the stores)
  const float* curves = table.curves.data() + static_cast<size_t>(k) * MaterialTable::kStride;
  const bool thinMaterial = constants.thinWalled != 0;
  const bool solid = constants.transmissionWeight > 0, coat = constants.coatWeight > 0;
  const bool interface = (constants.specularWeight > 0) | solid;
  const bool conductorE = constants.metalness > 0 || (interface && constants.roughSpecular != 0 && ((c.thinMask & mine) != 0 || thinMaterial));
  const bool needs[MaterialTable::kCurves] = {interface, solid, interface, solid, coat, coat, conductorE, constants.diffuseRoughness > 0};
  alignas(64) float value[MaterialTable::kCurves][N];
  for (int curve = 0; curve < MaterialTable::kCurves; ++curve) {
    float* __restrict v = value[curve];
    if (!needs[curve]) {
      for (int i = 0; i < N; ++i) v[i] = 1;
      continue;
    }
    curveLanes(curves + curve * kTableMu, c.at, c.frac, v);
  }
  for (int i = 0; i < N; ++i) {
    MaterialLane m = constants;
    const bool inside = sp.inside[i] != 0, thin = (c.thinOf[i] != 0) | thinMaterial;
    m.eSpecular = selectF(inside, value[MaterialTable::kSpecularReflectInside][i], value[MaterialTable::kSpecularReflect][i]);
    m.compSpecular = selectF(inside, value[MaterialTable::kSpecularCompInside][i], value[MaterialTable::kSpecularComp][i]);
    m.eCoat = value[MaterialTable::kCoatReflect][i], m.compCoat = value[MaterialTable::kCoatComp][i];
    m.eConductor = value[MaterialTable::kConductorE][i], m.eDiffuse = value[MaterialTable::kDiffuseE][i];
    float rough[3];
    const SurfaceLane closure = setupClosure<kParts>(m, c.cosO[i], inside, thin, rough);
    storeClosure<kAll, kFields>(kAll || c.of[i] == k, closure, rough, i, sp);
  }
}

void SurfaceDecoder::materialLanes(const RayPacket& rays, const std::int32_t mat[N], const UvLanes* uv, bool groundOnly,
                                   SurfacePacket& __restrict sp) const {
  // Each lane's closure at its cos θo and side (setupClosure), material by material of
  // the packet's (usually one or two; the lanes without a surface take the first's): per
  // material its constants loaded once, the curves it needs looked up, the closure's
  // arithmetic over all lanes, kept where the lane is the material's (separate loops:
  // each vectorises).
  const MaterialTable& table = s_.materialTable;
  std::int32_t flags = kLobeDiffuse;
  const std::uint32_t hitMask = laneBits(sp.hit), missMask = laneBits(rays.valid) & ~hitMask;
  sp.lambert = false;
  // A packet of sky alone has no closure to set up: its readers stop at sp.anyHit.
  if (hitMask == 0) {
    sp.lean = s_.leanClosures;
    finishMaterials(mat, flags, hitMask, missMask, sp);
    return;
  }
  const std::int32_t firstHit = mat[__builtin_ctz(hitMask)];
  ClosureLanes cl;
  // Each lane's surface is a sheet (a sheet's rough interface takes the conductor's
  // curve): read before the closures' stores, which write sp.thin.
  std::memcpy(cl.thinOf, sp.thin, sizeof cl.thinOf);
  cl.sheetLanes = laneBits(cl.thinOf), cl.thinMask = cl.sheetLanes & hitMask;
  for (int i = 0; i < N; ++i) cl.of[i] = sp.hit[i] ? mat[i] : firstHit;
  // A lean packet of the ground and the sky alone, the ground's materials Lambert's lobe
  // (the usual floor): each lane's closure is its material's constants, picked between
  // the ground's and the checker's (most packets of a frame; lambertLanes' stores, without
  // the loop over the packet's materials). It writes the fields storeClosure's
  // kFieldsDiffuse holds, by hand, but for the rough and base albedo, which are kd here
  // (sp.lambert; three stores a lane fewer, 0.6% of the bench frame): a SurfaceLane per
  // lane through storeClosure kept this loop scalar (18-24% slower frames of the ground),
  // so a field added there is added here.
  if (groundOnly && !uv && s_.leanClosures) {
    const std::int32_t g = s_.groundMaterial, c = s_.checkerMaterial >= 0 ? s_.checkerMaterial : g;
    const std::int32_t bg = table.bits[static_cast<size_t>(g)], bc = table.bits[static_cast<size_t>(c)];
    if ((bg & bc & MaterialTable::kMaterialLambert) != 0) {
      const MaterialLane &lg = table.lanes[static_cast<size_t>(g)], &lc = table.lanes[static_cast<size_t>(c)];
      const std::uint32_t onC = laneBitsEqual(cl.of, c), onG = laneBitsEqual(cl.of, g);
      flags |= (onG ? bg : 0) | (onC ? bc : 0);
      const float g0 = lg.base[0], g1 = lg.base[1], g2 = lg.base[2], c0 = lc.base[0], c1 = lc.base[1], c2 = lc.base[2];
      const std::int32_t thinG = lg.thinWalled != 0, thinC = lc.thinWalled != 0;
      for (int i = 0; i < N; ++i) {
        const bool checker = cl.of[i] == c;
        const float b0 = selectF(checker, c0, g0), b1 = selectF(checker, c1, g1), b2 = selectF(checker, c2, g2);
        sp.kd[0][i] = b0, sp.kd[1][i] = b1, sp.kd[2][i] = b2;  // (and the rough and base albedo: sp.lambert)
        sp.pass[i] = 0;
        sp.thin[i] = static_cast<std::int32_t>(cl.thinOf[i] != 0) | (checker ? thinC : thinG);
      }
      sp.lean = sp.lambert = true;  // (Lambert's bits: no delta lobe, none beyond the diffuse one)
      finishMaterials(mat, flags, hitMask, missMask, sp);
      return;
    }
  }
  // The packet's materials and their lanes: usually one or two. Each has a lane with a
  // surface when any lane has one (the others take the first's), so their flags are the
  // packet's.
  std::int32_t kindOf[N];
  std::uint32_t lanesOf[N];
  int kinds = 0;
  for (std::uint32_t left = 0xffffu; left != 0; ++kinds) {
    const std::int32_t k = cl.of[__builtin_ctz(left)];
    const std::uint32_t mine = laneBitsEqual(cl.of, k);
    left &= ~mine;
    kindOf[kinds] = k, lanesOf[kinds] = mine;
  }
  bool anyAngle = false;  // a material whose closure depends on cos θo (not Lambert's)
  for (int j = 0; j < kinds; ++j) {
    const std::int32_t b = table.bits[static_cast<size_t>(kindOf[j])];
    flags |= b;
    anyAngle |= (b & MaterialTable::kMaterialLambert) == 0;
  }
  if (anyAngle)
    for (int i = 0; i < N; ++i) {
      cl.cosO[i] = cosOut(sp, i);
      const TableCoord c = tableCoord(cl.cosO[i], kTableMu);
      cl.at[i] = c.i, cl.frac[i] = c.f;
    }
  // What the packet's consumers read of its closures (ClosureFields): under `direct`
  // without an environment, diffuse and rough dielectric lobes only light sampling's.
  const bool lean = s_.leanClosures && (flags & MaterialTable::kMaterialDelta) == 0 && (flags & kAllLobes & ~kClassicLobes) == 0;
  const int fields = !lean ? kFieldsFull : (flags & kLobeSpecular) != 0 ? kFieldsClassic : kFieldsDiffuse;
  sp.lean = lean;
  for (int j = 0; j < kinds; ++j) {
    const std::int32_t k = kindOf[j];
    const std::uint32_t mine = lanesOf[j];
    const std::int32_t bits = table.bits[static_cast<size_t>(k)];
    if (uv && (bits & MaterialTable::kMaterialTextured) != 0) {
      texturedClosures(*uv, k, mine, cl.cosO, cl.at, cl.frac, fields, sp);
      continue;
    }
    // The first material's closure goes to every lane (the others' overwrite theirs after;
    // no selects), unless a later one's textures store only its own lanes.
    const bool all = mine == 0xffffu || (j == 0 && !uv);
    if ((bits & MaterialTable::kMaterialLambert) != 0) {
      withClosureFields(fields, [&](auto kFields) SPINDLE_LANE_LAMBDA {
        withAll(all, [&](auto kAll) SPINDLE_LANE_LAMBDA { lambertLanes<decltype(kAll)::value, decltype(kFields)::value>(k, cl, sp); });
      });
      continue;
    }
    // A dielectric over a diffuse base (the first materials' kind) without the parts it
    // lacks, and without the exact Fresnel factor where every lane's interface is rough
    // and no sheet; in a lean packet, only what light sampling reads of it.
    const MaterialLane& constants = table.lanes[static_cast<size_t>(k)];
    const bool classic = !(constants.transmissionWeight > 0) && !(constants.coatWeight > 0) && !(constants.metalness > 0);
    const bool tabled = constants.roughSpecular != 0 && constants.thinWalled == 0 && (cl.sheetLanes & mine) == 0;
    auto run = [&](auto kParts, auto kFields) SPINDLE_LANE_LAMBDA {
      withAll(all, [&](auto kAll) SPINDLE_LANE_LAMBDA {
        closureLanes<decltype(kParts)::value, decltype(kAll)::value, decltype(kFields)::value>(k, mine, cl, sp);
      });
    };
    if (classic && tabled)
      withClosureFields(fields, [&](auto kFields) SPINDLE_LANE_LAMBDA { run(std::integral_constant<unsigned, kClosureTabled>{}, kFields); });
    else if (classic)
      withClosureFields(fields, [&](auto kFields) SPINDLE_LANE_LAMBDA { run(std::integral_constant<unsigned, 0>{}, kFields); });
    else  // (the parts it has, of the conductor, the transmission and the coat)
      withParts(constants, [&](auto kParts) SPINDLE_LANE_LAMBDA { run(kParts, std::integral_constant<int, kFieldsFull>{}); });
  }
  finishMaterials(mat, flags, hitMask, missMask, sp);
}

void SurfaceDecoder::finishMaterials(const std::int32_t mat[N], std::int32_t flags, std::uint32_t hitMask, std::uint32_t missMask,
                                     SurfacePacket& __restrict sp) const {
  // Emission (read only where the scene has some), and Beer-Lambert inside an absorbing
  // solid: transmission_color after transmission_depth (read only where anyAbsorb).
  const bool absorb = (flags & MaterialTable::kMaterialAbsorbs) != 0;
  if (s_.emissive)
    for (int i = 0; i < N; ++i) {
      const Material& m = s_.materials[static_cast<size_t>(mat[i])];
      sp.er[i] = m.emission.x, sp.eg[i] = m.emission.y, sp.eb[i] = m.emission.z;
    }
  if (absorb)
    for (int k = 0; k < 3; ++k)
      for (int i = 0; i < N; ++i) sp.absorb[k][i] = 1;
  if (absorb)
    for (int i = 0; i < N; ++i) {
      const Material& m = s_.materials[static_cast<size_t>(mat[i])];
      if (!sp.inside[i] || !(m.transmissionDepth > 0)) continue;
      for (int k = 0; k < 3; ++k) sp.absorb[k][i] = powPlain(m.transmissionColor[k], sp.t[i] / m.transmissionDepth);
    }
  sp.anyHit = hitMask != 0, sp.anyMiss = missMask != 0;
  sp.lobes = static_cast<unsigned>(flags) & unsigned{kAllLobes};
  sp.anyDelta = (flags & MaterialTable::kMaterialDelta) != 0, sp.anyAbsorb = absorb;
}

template <bool kObjects>
void SurfaceDecoder::surfaceLanes(const RayPacket& rays, const HitPacket& hits, const DecodeLanes& d, SurfacePacket& __restrict sp,
                                  std::int32_t* __restrict mat) const {
  // (sp and mat __restrict: else GCC checks the rays against every store for overlap.)
  const float(&gw)[3][N] = d.gw, (&nw)[3][N] = d.nw, (&objId)[N] = d.objId;
  const std::int32_t(&instOf)[N] = d.instOf, (&objMat)[N] = d.objMat, (&objSolid)[N] = d.objSolid;
  // Straight-line lane arithmetic with selects, so that the compiler vectorises it: the
  // hit point, world normals facing the viewer, the material.
  const float invChecker = 1.0f / s_.checkerSize;
  const int groundMat = s_.groundMaterial;
  const int checkerStep = s_.checkerMaterial >= 0 ? s_.checkerMaterial - s_.groundMaterial : 0;
  for (int i = 0; i < N; ++i) {
    const float dx = rays.dx[i], dy = rays.dy[i], dz = rays.dz[i];
    const bool ground = (rays.valid[i] != 0) & (hits.instance[i] == kGroundHit);
    const float t = rays.tfar[i];  // the hit's distance, or the ray's end on a miss
    const float px = rays.ox[i] + t * dx, py = rays.oy[i] + t * dy, pz = rays.oz[i] + t * dz;
    float gx = 0, gy = 0, gz = 1, nx = 0, ny = 0, nz = 1;
    if constexpr (kObjects) {
      // glm's normalize, operation for operation.
      const float gl = 1.0f / std::sqrt(gw[0][i] * gw[0][i] + gw[1][i] * gw[1][i] + gw[2][i] * gw[2][i]);
      gx = gw[0][i] * gl, gy = gw[1][i] * gl, gz = gw[2][i] * gl;
      const float nl = 1.0f / std::sqrt(nw[0][i] * nw[0][i] + nw[1][i] * nw[1][i] + nw[2][i] * nw[2][i]);
      nx = nw[0][i] * nl, ny = nw[1][i] * nl, nz = nw[2][i] * nl;
      // Face the viewer: the geometric normal first, then the shading normal on its side.
      const float gFlip = gx * dx + gy * dy + gz * dz > 0 ? -1.0f : 1.0f;
      gx *= gFlip, gy *= gFlip, gz *= gFlip;
      const float nFlip = nx * gx + ny * gy + nz * gz < 0 ? -1.0f : 1.0f;
      nx *= nFlip, ny *= nFlip, nz *= nFlip;
    }
    // The ground's normal faces the side the ray came from; its checker parity is a
    // coin flip per lane.
    const float groundNz = dz < 0 ? 1.0f : -1.0f;
    nx = ground ? 0.0f : nx, ny = ground ? 0.0f : ny, nz = ground ? groundNz : nz;
    gx = ground ? 0.0f : gx, gy = ground ? 0.0f : gy, gz = ground ? groundNz : gz;
    const int parity = floorParity(px * invChecker) ^ floorParity(py * invChecker);
    // Integer selects as masks: GCC's if-conversion leaves int ?: on a float condition as a branch.
    const int groundMask = -static_cast<int>(ground);
    const int material = ((groundMat + (-parity & checkerStep)) & groundMask) | (objMat[i] & ~groundMask);
    const float all = px + py + pz + nx + ny + nz;
    // Sky, or NaN or infinity somewhere (a degenerate hit, left dark): no surface.
    const bool hit = (ground | (instOf[i] >= 0)) & (all - all == 0);
    const float scale = 1e-4f * std::max(std::max(1.0f, std::abs(px)), std::max(std::abs(py), std::abs(pz)));
    sp.hit[i] = hit ? 1 : 0;
    sp.px[i] = hit ? px : 0, sp.py[i] = hit ? py : 0, sp.pz[i] = hit ? pz : 0;
    sp.nx[i] = hit ? nx : 0, sp.ny[i] = hit ? ny : 0, sp.nz[i] = hit ? nz : 1;
    sp.gx[i] = hit ? gx : 0, sp.gy[i] = hit ? gy : 0, sp.gz[i] = hit ? gz : 1;
    sp.ox[i] = hit ? px + gx * scale : 0, sp.oy[i] = hit ? py + gy * scale : 0, sp.oz[i] = hit ? pz + gz * scale : 0;
    sp.wx[i] = -dx, sp.wy[i] = -dy, sp.wz[i] = -dz;
    sp.t[i] = t;
    sp.time[i] = rays.time[i];
    sp.id[i] = ground ? 0.0f : objId[i];
    mat[i] = hit ? material : 0;
  }
  // Inside its solid: the ray runs along the normal that faces out; a sheet (the ground,
  // an open surface: objSolid 0) has no inside. (A loop of its own: in the one above,
  // these stores kept it scalar.)
  for (int i = 0; i < N; ++i) {
    const float along = kObjects ? static_cast<float>(objSolid[i]) * (nw[0][i] * rays.dx[i] + nw[1][i] * rays.dy[i] + nw[2][i] * rays.dz[i]) : 0.0f;
    sp.inside[i] = static_cast<std::int32_t>(along > 0) & sp.hit[i];
    sp.thin[i] = static_cast<std::int32_t>(objSolid[i] == 0);  // (the material may make a solid's surface one too)
  }
}

SPINDLE_HOT void SurfaceDecoder::decode(const RayPacket& rays, const HitPacket& hits, SurfacePacket& sp) const {
  DecodeLanes d;
  const int distinctCount = gatherNormals(rays, hits, d);
  objectLanes(rays, hits, distinctCount, d);
  // The surfaces; without objects in the packet (ground and sky only), a cheaper loop.
  alignas(64) std::int32_t mat[N];
  if (distinctCount > 0) surfaceLanes<true>(rays, hits, d, sp, mat);
  else surfaceLanes<false>(rays, hits, d, sp, mat);
  std::memcpy(sp.material, mat, sizeof mat);
  // Texture coordinates, only where the packet hits a material with maps.
  std::int32_t mapped = 0;
  if (s_.textures)
    for (int i = 0; i < N; ++i)
      mapped |= s_.materialTable.bits[static_cast<size_t>(mat[i])] & -sp.hit[i] &
                (MaterialTable::kMaterialTextured | MaterialTable::kMaterialSurfaceMap);
  if (!mapped) return materialLanes(rays, mat, nullptr, distinctCount == 0, sp);
  UvLanes uv;
  uvLanes(rays, hits, d, sp, uv);
  if (mapped & MaterialTable::kMaterialSurfaceMap) surfaceMapLanes(uv, mat, sp);
  materialLanes(rays, mat, &uv, distinctCount == 0, sp);
}

}  // namespace spindle::SPINDLE_KERNEL_NS
