// Decoding Embree's hits into surfaces for shading (surface_packet.h). Compiled once per
// instruction set, as the integrators are.
#include <algorithm>

#include "trace/surface_packet.h"

namespace spindle::SPINDLE_KERNEL_NS {

namespace {

/// Where `sel`, lane i becomes the object's: its geometric and shading normals through
/// M (lane_math.h's M · v: glm's mat3 * vec3, operation for operation), its id and its
/// material. Inlined into the lane loops, which GCC then vectorises.
SPINDLE_LANE void takeLane(int i, bool sel, const Mat3& M, const HitPacket& hits, const float* nox,
                                            const float* noy, const float* noz, float (&gw)[3][N], float (&nw)[3][N],
                                            float* objId, std::int32_t* objMat, float objectId, std::int32_t material) {
  const std::int32_t selMask = -static_cast<std::int32_t>(sel);
  const V3 g = M * V3{hits.ngx[i], hits.ngy[i], hits.ngz[i]}, n = M * V3{nox[i], noy[i], noz[i]};
  gw[0][i] = sel ? g.x : gw[0][i], gw[1][i] = sel ? g.y : gw[1][i], gw[2][i] = sel ? g.z : gw[2][i];
  nw[0][i] = sel ? n.x : nw[0][i], nw[1][i] = sel ? n.y : nw[1][i], nw[2][i] = sel ? n.z : nw[2][i];
  objId[i] = sel ? objectId : objId[i];
  objMat[i] = (material & selMask) | (objMat[i] & ~selMask);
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
  for (int i = 0; i < N; ++i) d.objId[i] = 0, d.objMat[i] = 0;
  if (distinctCount > 0)  // (the normals are read only when the packet has objects)
    for (int i = 0; i < N; ++i) d.gw[0][i] = d.gw[1][i] = d.nw[0][i] = d.nw[1][i] = 0, d.gw[2][i] = d.nw[2][i] = 1;
  for (int k = 0; k < distinctCount; ++k) {
    const FrameInstance& fi = f_.instances[static_cast<size_t>(d.distinct[k])];
    const Mat3& M3 = fi.normalFromObject;
    const std::int32_t id = d.distinct[k], material = fi.material;
    const float objectId = fi.id;
    if (fi.motion >= 0) {
      movingLanes(rays, hits, fi, id, d);
      continue;
    }
    for (int i = 0; i < N; ++i) takeLane(i, d.instOf[i] == id, M3, hits, d.nox, d.noy, d.noz, d.gw, d.nw, d.objId, d.objMat, objectId, material);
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
      takeLane(i, stepOf[i] == k, R, hits, d.nox, d.noy, d.noz, d.gw, d.nw, d.objId, d.objMat, fi.id, fi.material);
    }
  }
}

void SurfaceDecoder::materialLanes(const RayPacket& rays, const std::int32_t mat[N], SurfacePacket& __restrict sp) const {
  // Per distinct material of the packet (usually one or two), over all lanes with
  // selects; lane by lane past the first 64 materials.
  std::int32_t hitBits = 0, missBits = 0;
  for (int i = 0; i < N; ++i) hitBits |= sp.hit[i], missBits |= (rays.valid[i] != 0) & (sp.hit[i] == 0);
  bool anySpecular = false, anyReflective = false;
  const Material* materials = s_.materials.data();
  // One material over the whole packet (the common case, and every miss): its values in
  // every lane, with no mask of the materials present to build.
  const std::int32_t first = mat[0];
  std::int32_t differ = 0;
  for (int i = 0; i < N; ++i) differ |= mat[i] ^ first;
  const bool uniform = differ == 0;
  std::uint64_t present = 0;
  bool beyond = false;
  if (!uniform) {
    // In 32-bit halves, whose variable shifts vectorise (64-bit ones stay scalar).
    std::uint32_t low = 0, high = 0, over = 0;
    for (int i = 0; i < N; ++i) {
      const auto m = static_cast<std::uint32_t>(mat[i]);
      const std::uint32_t bit = 1u << (m & 31u);
      over |= m >> 6;  // nonzero past the first 64 materials
      low |= bit & (0u - static_cast<std::uint32_t>(m < 32));
      high |= bit & (0u - static_cast<std::uint32_t>(m - 32u < 32u));
    }
    present = (std::uint64_t{high} << 32) | low;
    beyond = over != 0;
  }
  if (uniform) {
    const Material& m = materials[first];
    anySpecular = m.specular > 0, anyReflective = m.reflectivity > 0;
    const float ar = m.albedo.x, ag = m.albedo.y, ab = m.albedo.z, spec = m.specular, expo = m.exponent;
    const float refl = m.reflectivity, er = m.emission.x, eg = m.emission.y, eb = m.emission.z;
    for (int i = 0; i < N; ++i) {
      sp.ar[i] = ar, sp.ag[i] = ag, sp.ab[i] = ab, sp.spec[i] = spec, sp.expo[i] = expo, sp.refl[i] = refl;
      sp.er[i] = er, sp.eg[i] = eg, sp.eb[i] = eb;
    }
  } else if (beyond) {
    for (int i = 0; i < N; ++i) {
      const Material& m = materials[mat[i]];
      sp.ar[i] = m.albedo.x, sp.ag[i] = m.albedo.y, sp.ab[i] = m.albedo.z;
      sp.spec[i] = m.specular, sp.expo[i] = m.exponent, sp.refl[i] = m.reflectivity;
      sp.er[i] = m.emission.x, sp.eg[i] = m.emission.y, sp.eb[i] = m.emission.z;
      anySpecular |= m.specular > 0, anyReflective |= m.reflectivity > 0;
    }
  } else {
    for (; present != 0; present &= present - 1) {
      const std::int32_t k = __builtin_ctzll(present);
      const Material& m = materials[k];
      anySpecular |= m.specular > 0, anyReflective |= m.reflectivity > 0;
      const float ar = m.albedo.x, ag = m.albedo.y, ab = m.albedo.z, spec = m.specular, expo = m.exponent;
      const float refl = m.reflectivity, er = m.emission.x, eg = m.emission.y, eb = m.emission.z;
      for (int i = 0; i < N; ++i) {
        const bool sel = mat[i] == k;
        sp.ar[i] = sel ? ar : sp.ar[i], sp.ag[i] = sel ? ag : sp.ag[i], sp.ab[i] = sel ? ab : sp.ab[i];
        sp.spec[i] = sel ? spec : sp.spec[i], sp.expo[i] = sel ? expo : sp.expo[i], sp.refl[i] = sel ? refl : sp.refl[i];
        sp.er[i] = sel ? er : sp.er[i], sp.eg[i] = sel ? eg : sp.eg[i], sp.eb[i] = sel ? eb : sp.eb[i];
      }
    }
  }
  sp.anyHit = hitBits != 0, sp.anyMiss = missBits != 0, sp.anySpecular = anySpecular, sp.anyReflective = anyReflective;
}

template <bool kObjects>
void SurfaceDecoder::surfaceLanes(const RayPacket& rays, const HitPacket& hits, const float gw[3][N], const float nw[3][N],
                               const std::int32_t instOf[N], const std::int32_t objMat[N], const float objId[N],
                               SurfacePacket& sp, std::int32_t mat[N]) const {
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
}

void SurfaceDecoder::decode(const RayPacket& rays, const HitPacket& hits, SurfacePacket& sp) const {
  DecodeLanes d;
  const int distinctCount = gatherNormals(rays, hits, d);
  objectLanes(rays, hits, distinctCount, d);
  // The surfaces; without objects in the packet (ground and sky only), a cheaper loop.
  alignas(64) std::int32_t mat[N];
  if (distinctCount > 0) surfaceLanes<true>(rays, hits, d.gw, d.nw, d.instOf, d.objMat, d.objId, sp, mat);
  else surfaceLanes<false>(rays, hits, d.gw, d.nw, d.instOf, d.objMat, d.objId, sp, mat);
  materialLanes(rays, mat, sp);
}

}  // namespace spindle::SPINDLE_KERNEL_NS
