#include "trace/packet_tracer.h"

#include <cmath>
#include <limits>
#include <type_traits>

#include "trace/sampling.h"

// Compiled once per instruction set (CMakeLists.txt); each build in its own namespace.
#ifndef SPINDLE_KERNEL_NS
#define SPINDLE_KERNEL_NS kernel_baseline
#endif

namespace spindle::SPINDLE_KERNEL_NS {

namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kInvPi = 0.318309886183790671f;
constexpr int N = kPacketSize;

/// The surfaces a packet hit, one lane per ray, normals facing the incoming ray.
struct alignas(64) SurfacePacket {
  float px[N], py[N], pz[N];
  float nx[N], ny[N], nz[N];  // shading normal
  float gx[N], gy[N], gz[N];  // geometric normal
  float ox[N], oy[N], oz[N];  // shadow/mirror ray origin: p nudged off the surface
  float wx[N], wy[N], wz[N];  // towards the viewer (-ray direction)
  float ar[N], ag[N], ab[N];  // albedo
  float er[N], eg[N], eb[N];  // emission (filled only when the scene has some)
  float spec[N], expo[N], refl[N];
  float t[N], id[N];
  float time[N];  // the ray's shutter time: shadow and mirror rays see the scene then too
  std::int32_t hit[N];  // 1: a surface, 0: sky or an inactive lane
  bool anyHit, anySpecular;  // over the packet: lets whole loops be skipped
};

/// Per-lane sums over the samples of a pixel.
struct alignas(64) PixelSums {
  float r[N] = {}, g[N] = {}, b[N] = {}, coverage[N] = {};
  float nx[N] = {}, ny[N] = {}, nz[N] = {}, ar[N] = {}, ag[N] = {}, ab[N] = {};
  float depth[N], id[N] = {};
  float mu[N] = {}, mv[N] = {};  // the motion pass, of the nearest hit
};

bool finite3(float x, float y, float z) { return std::isfinite(x) && std::isfinite(y) && std::isfinite(z); }

// The kernels call no glm function that is not a plain accessor: one emitted out of line
// here could be picked by the linker for the baseline build (tests/kernel_symbols.sh).
// Hence the hand-written arithmetic below.

/// A 3x3 matrix, column-major as glm's: m[column][row].
struct Mat3 {
  float m[3][3];
  void apply(float x, float y, float z, float& ox, float& oy, float& oz) const {
    ox = m[0][0] * x + m[1][0] * y + m[2][0] * z;
    oy = m[0][1] * x + m[1][1] * y + m[2][1] * z;
    oz = m[0][2] * x + m[1][2] * y + m[2][2] * z;
  }
};

/// A moving instance's normal matrix R(q(t)) · S(t)⁻¹ at shutter time t, interpolated as
/// Embree interpolates the transform (SLERP on the short arc, linear scale).
Mat3 movingNormalMatrix(const MovingInstance& m, float time) {
  const int n = static_cast<int>(m.steps.size()) - 1;
  float x = (time - m.start) / (m.end - m.start) * static_cast<float>(n);
  x = x > 0 ? (x < static_cast<float>(n) ? x : static_cast<float>(n)) : 0.0f;
  const int k = std::min(static_cast<int>(x), n - 1);
  const float f = x - static_cast<float>(k);
  const MotionStep& a = m.steps[static_cast<size_t>(k)];
  const MotionStep& b = m.steps[static_cast<size_t>(k + 1)];
  const float a0 = a.rotation.w, a1 = a.rotation.x, a2 = a.rotation.y, a3 = a.rotation.z;
  float b0 = b.rotation.w, b1 = b.rotation.x, b2 = b.rotation.y, b3 = b.rotation.z;
  float d = a0 * b0 + a1 * b1 + a2 * b2 + a3 * b3;
  if (d < 0) b0 = -b0, b1 = -b1, b2 = -b2, b3 = -b3, d = -d;
  float wa = 1 - f, wb = f;
  if (!(d > 0.9995f)) {
    const float theta = std::acos(d), sinTheta = std::sin(theta);
    wa = std::sin((1 - f) * theta) / sinTheta, wb = std::sin(f * theta) / sinTheta;
  }
  float qw = a0 * wa + b0 * wb, qx = a1 * wa + b1 * wb, qy = a2 * wa + b2 * wb, qz = a3 * wa + b3 * wb;
  const float len = 1.0f / std::sqrt(qw * qw + qx * qx + qy * qy + qz * qz);
  qw *= len, qx *= len, qy *= len, qz *= len;
  const float sx = a.scale.x + (b.scale.x - a.scale.x) * f, sy = a.scale.y + (b.scale.y - a.scale.y) * f,
              sz = a.scale.z + (b.scale.z - a.scale.z) * f;
  // The rotation matrix of q (glm's mat3_cast), its columns divided by the scale.
  const float xx = qx * qx, yy = qy * qy, zz = qz * qz, xz = qx * qz, xy = qx * qy, yz = qy * qz;
  const float wx = qw * qx, wy = qw * qy, wz = qw * qz;
  Mat3 r;
  r.m[0][0] = (1 - 2 * (yy + zz)) / sx, r.m[0][1] = 2 * (xy + wz) / sx, r.m[0][2] = 2 * (xz - wy) / sx;
  r.m[1][0] = 2 * (xy - wz) / sy, r.m[1][1] = (1 - 2 * (xx + zz)) / sy, r.m[1][2] = 2 * (yz + wx) / sy;
  r.m[2][0] = 2 * (xz + wy) / sz, r.m[2][1] = 2 * (yz - wx) / sz, r.m[2][2] = (1 - 2 * (xx + yy)) / sz;
  return r;
}

/// M · (x, y, z, 1).
inline void transformPoint(const Mat4f& M, float x, float y, float z, float out[4]) {
  for (int r = 0; r < 4; ++r) out[r] = M.m[0][r] * x + M.m[1][r] * y + M.m[2][r] * z + M.m[3][r];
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

class BlockTracer {
 public:
  BlockTracer(const TracerScene& s, const FrameData& f, FrameStats& st) : s_(s), f_(f), stats_(st) {}

  void trace(RayHitPacket& packet, const float weight[3][N], int depth, const std::uint64_t key[N], float radiance[3][N],
             PixelSums* first);

 private:
  void decodeHits(const RayPacket& rays, const HitPacket& hits, SurfacePacket& sp) const;
  void screenMotion(const HitPacket& hits, const SurfacePacket& sp, int i, float& u, float& v) const;
  template <bool kObjects>
  void surfaceLanes(const RayPacket& rays, const float gw[3][N], const float nw[3][N], const std::int32_t instOf[N],
                    const std::int32_t objMat[N], const float objId[N], SurfacePacket& sp, std::int32_t mat[N]) const;
  template <bool kSpecular>
  void pointLight(const Light& light, const SurfacePacket& sp, RayPacket& shadow, float contrib[3][N]) const;
  void sampledLight(const Light& light, int li, int k, int depth, const std::uint64_t key[N], const SurfacePacket& sp,
                    RayPacket& shadow, float contrib[3][N]) const;

  const TracerScene& s_;
  const FrameData& f_;
  FrameStats& stats_;
};

int activeLanes(const RayPacket& p) {
  int n = 0;
  for (int i = 0; i < N; ++i) n += p.valid[i] != 0;
  return n;
}

void BlockTracer::decodeHits(const RayPacket& rays, const HitPacket& hits, SurfacePacket& sp) const {
  // 1. Gather, lane by lane, the interpolated shading normal in object space; note the
  //    distinct instances hit (a packet covers 4x4 pixels: usually one or two).
  alignas(64) float nox[N], noy[N], noz[N];
  alignas(64) std::int32_t instOf[N];  // the instance hit, or -1
  int distinct[N], distinctCount = 0;
  for (int i = 0; i < N; ++i) {
    const unsigned inst = hits.instance[i];
    const bool obj = rays.valid[i] != 0 && inst != kNoHit;
    instOf[i] = obj ? static_cast<std::int32_t>(inst) : -1;
    nox[i] = noy[i] = 0, noz[i] = 1;
    if (!obj) continue;
    const TriangleMesh& mesh = *f_.instances[inst].mesh;
    const glm::uvec3 ni = mesh.normalIndices[hits.prim[i]];
    const glm::vec3 &a = mesh.normals[ni.x], &b = mesh.normals[ni.y], &c = mesh.normals[ni.z];
    const float u = hits.u[i], v = hits.v[i], w = 1 - u - v;
    nox[i] = w * a.x + u * b.x + v * c.x;
    noy[i] = w * a.y + u * b.y + v * c.y;
    noz[i] = w * a.z + u * b.z + v * c.z;
    if (distinctCount == 0 || distinct[distinctCount - 1] != instOf[i]) {
      bool seen = false;
      for (int k = 0; k < distinctCount; ++k) seen |= distinct[k] == instOf[i];
      if (!seen) distinct[distinctCount++] = instOf[i];
    }
  }

  // 2. Per distinct instance, over all lanes with selects: object-space normals to world
  //    space (glm's mat3 * vec3, operation for operation), the material and the id.
  alignas(64) float gw[3][N], nw[3][N], objId[N];
  alignas(64) std::int32_t objMat[N];
  for (int i = 0; i < N; ++i) gw[0][i] = gw[1][i] = nw[0][i] = nw[1][i] = 0, gw[2][i] = nw[2][i] = 1, objId[i] = 0, objMat[i] = 0;
  for (int k = 0; k < distinctCount; ++k) {
    const FrameInstance& fi = f_.instances[static_cast<size_t>(distinct[k])];
    const glm::mat3& M = fi.normalFromObject;
    const float m00 = M[0][0], m01 = M[0][1], m02 = M[0][2], m10 = M[1][0], m11 = M[1][1], m12 = M[1][2];
    const float m20 = M[2][0], m21 = M[2][1], m22 = M[2][2];
    const std::int32_t id = distinct[k], material = fi.material;
    const float objectId = fi.id;
    if (fi.motion >= 0) {
      // Moving in the shutter: each lane's normals at its ray's time.
      const MovingInstance& motion = f_.motions[static_cast<size_t>(fi.motion)];
      for (int i = 0; i < N; ++i) {
        if (instOf[i] != id) continue;
        const Mat3 L = movingNormalMatrix(motion, rays.time[i]);
        L.apply(hits.ngx[i], hits.ngy[i], hits.ngz[i], gw[0][i], gw[1][i], gw[2][i]);
        L.apply(nox[i], noy[i], noz[i], nw[0][i], nw[1][i], nw[2][i]);
        objId[i] = objectId;
        objMat[i] = material;
      }
      continue;
    }
    for (int i = 0; i < N; ++i) {
      const bool sel = instOf[i] == id;
      const std::int32_t selMask = -static_cast<std::int32_t>(sel);
      const float ngx = hits.ngx[i], ngy = hits.ngy[i], ngz = hits.ngz[i];
      const float g0 = m00 * ngx + m10 * ngy + m20 * ngz, g1 = m01 * ngx + m11 * ngy + m21 * ngz, g2 = m02 * ngx + m12 * ngy + m22 * ngz;
      const float n0 = m00 * nox[i] + m10 * noy[i] + m20 * noz[i], n1 = m01 * nox[i] + m11 * noy[i] + m21 * noz[i],
                  n2 = m02 * nox[i] + m12 * noy[i] + m22 * noz[i];
      gw[0][i] = sel ? g0 : gw[0][i], gw[1][i] = sel ? g1 : gw[1][i], gw[2][i] = sel ? g2 : gw[2][i];
      nw[0][i] = sel ? n0 : nw[0][i], nw[1][i] = sel ? n1 : nw[1][i], nw[2][i] = sel ? n2 : nw[2][i];
      objId[i] = sel ? objectId : objId[i];
      objMat[i] = (material & selMask) | (objMat[i] & ~selMask);
    }
  }

  // 2. The surfaces; without objects in the packet (ground and sky only), a cheaper loop.
  alignas(64) std::int32_t mat[N];
  if (distinctCount > 0) surfaceLanes<true>(rays, gw, nw, instOf, objMat, objId, sp, mat);
  else surfaceLanes<false>(rays, gw, nw, instOf, objMat, objId, sp, mat);

  // 3. The materials' parameters, gathered per lane.
  bool anyHit = false, anySpecular = false;
  for (int i = 0; i < N; ++i) {
    const Material& m = s_.materials[static_cast<size_t>(mat[i])];
    sp.ar[i] = m.albedo.x, sp.ag[i] = m.albedo.y, sp.ab[i] = m.albedo.z;
    sp.spec[i] = m.specular, sp.expo[i] = m.exponent, sp.refl[i] = m.reflectivity;
    anyHit |= sp.hit[i] != 0;
    anySpecular |= m.specular > 0;
  }
  if (s_.emissive)
    for (int i = 0; i < N; ++i) {
      const Material& m = s_.materials[static_cast<size_t>(mat[i])];
      sp.er[i] = m.emission.x, sp.eg[i] = m.emission.y, sp.eb[i] = m.emission.z;
    }
  sp.anyHit = anyHit, sp.anySpecular = anySpecular;
}

/// Where lane i's surface point is on screen at this frame's time and at the next
/// frame's, the difference in pixels (+u right, +v up); 0 where either is behind the camera.
void BlockTracer::screenMotion(const HitPacket& hits, const SurfacePacket& sp, int i, float& u, float& v) const {
  float now[4] = {sp.px[i], sp.py[i], sp.pz[i], 1}, next[4] = {now[0], now[1], now[2], 1};  // the ground stays put
  if (sp.id[i] != 0) {
    // The hit on the object's own mesh, carried by its transforms at both frames.
    const FrameInstance& fi = f_.instances[hits.instance[i]];
    const glm::uvec3 t = fi.mesh->triangles[hits.prim[i]];
    const float bu = hits.u[i], bv = hits.v[i], bw = 1 - bu - bv;
    const glm::vec3 &p0 = fi.mesh->positions[t.x], &p1 = fi.mesh->positions[t.y], &p2 = fi.mesh->positions[t.z];
    const float px = bw * p0.x + bu * p1.x + bv * p2.x, py = bw * p0.y + bu * p1.y + bv * p2.y, pz = bw * p0.z + bu * p1.z + bv * p2.z;
    transformPoint(f_.objectNow[static_cast<size_t>(fi.object)], px, py, pz, now);
    transformPoint(f_.objectNext[static_cast<size_t>(fi.object)], px, py, pz, next);
  }
  float a[4], b[4];
  transformPoint(f_.ndcNow, now[0], now[1], now[2], a);
  transformPoint(f_.ndcNext, next[0], next[1], next[2], b);
  const bool ok = a[3] > 0 && b[3] > 0;
  u = ok ? (b[0] / b[3] - a[0] / a[3]) * static_cast<float>(s_.width) : 0.0f;
  v = ok ? (a[1] / a[3] - b[1] / b[3]) * static_cast<float>(s_.height) : 0.0f;
}

template <bool kObjects>
void BlockTracer::surfaceLanes(const RayPacket& rays, const float gw[3][N], const float nw[3][N],
                               const std::int32_t instOf[N], const std::int32_t objMat[N], const float objId[N],
                               SurfacePacket& sp, std::int32_t mat[N]) const {
  // Straight-line lane arithmetic with selects, so that the compiler vectorises it: the
  // ground plane, the hit point, world normals facing the viewer, the material.
  const float gh = s_.groundHeight, invChecker = 1.0f / s_.checkerSize;
  const bool groundOn = s_.ground;
  const int groundMat = s_.groundMaterial;
  const int checkerStep = s_.checkerMaterial >= 0 ? s_.checkerMaterial - s_.groundMaterial : 0;
  for (int i = 0; i < N; ++i) {
    const float dx = rays.dx[i], dy = rays.dy[i], dz = rays.dz[i];
    const float tg = (gh - rays.oz[i]) / dz;
    const bool ground = groundOn & (rays.valid[i] != 0) & (dz != 0) & (tg > rays.tnear[i]) & (tg < rays.tfar[i]);
    const float t = ground ? tg : rays.tfar[i];  // the hit's distance, or the ray's end on a miss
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

/// n·h for the glossy lobe, with h = wo + wi unnormalised: one definition for the point
/// lights' lane loop and for every other light (shadeLane).
inline float halfVectorCosine(float nx, float ny, float nz, float hx, float hy, float hz) {
  return std::max(0.0f, (nx * hx + ny * hy + nz * hz) / std::sqrt(hx * hx + hy * hy + hz * hz));
}

/// Whether the ground plane z = height lies between a shading point at height oz and a
/// light reached along a direction with z component wiz within tfar (a horizontal wiz
/// gives an infinite or NaN distance: not between). One definition for every light.
inline bool groundBetween(bool ground, float height, float oz, float wiz, float tfar) {
  const float tg = (height - oz) / wiz;
  return ground & (tg > 0) & (tg < tfar);
}

/// BRDF (Lambert + normalised Blinn-Phong with Schlick's rational power) times the
/// irradiance E·cosθ, for lane i; for every light but points (pointLight, in lanes).
inline void shadeLane(const SurfacePacket& sp, int i, float wix, float wiy, float wiz, float cosS, const glm::vec3& irradiance,
                      float contrib[3][N]) {
  float spec = 0;
  if (sp.spec[i] > 0) {
    const float hx = sp.wx[i] + wix, hy = sp.wy[i] + wiy, hz = sp.wz[i] + wiz;
    spec = specularLobe(sp.spec[i], sp.expo[i], halfVectorCosine(sp.nx[i], sp.ny[i], sp.nz[i], hx, hy, hz));
  }
  contrib[0][i] = (sp.ar[i] * kInvPi + spec) * irradiance.x * cosS;
  contrib[1][i] = (sp.ag[i] * kInvPi + spec) * irradiance.y * cosS;
  contrib[2][i] = (sp.ab[i] * kInvPi + spec) * irradiance.z * cosS;
}

/// Fills lane i of a shadow packet; false when the ground plane already blocks it.
inline bool shadowLane(const TracerScene& s, const SurfacePacket& sp, int i, float wix, float wiy, float wiz, float tfar,
                       RayPacket& shadow) {
  if (groundBetween(s.ground, s.groundHeight, sp.oz[i], wiz, tfar)) return false;
  shadow.valid[i] = -1;
  shadow.ox[i] = sp.ox[i], shadow.oy[i] = sp.oy[i], shadow.oz[i] = sp.oz[i];
  shadow.dx[i] = wix, shadow.dy[i] = wiy, shadow.dz[i] = wiz;
  shadow.tnear[i] = 0;
  shadow.tfar[i] = tfar;
  shadow.time[i] = sp.time[i];
  return true;
}

template <bool kSpecular>
void BlockTracer::pointLight(const Light& light, const SurfacePacket& sp, RayPacket& shadow, float contrib[3][N]) const {
  // Straight-line lane arithmetic with selects, so that the compiler vectorises it.
  const glm::vec3 L = light.position;
  const float Pr = light.power.x, Pg = light.power.y, Pb = light.power.z;
  const float gh = s_.groundHeight;
  const bool ground = s_.ground;
  for (int i = 0; i < N; ++i) {
    const PointLightGeometry g = pointLightGeometry(L, sp.px[i], sp.py[i], sp.pz[i]);
    const float d2 = g.d2, invD = g.invD, wix = g.wix, wiy = g.wiy, wiz = g.wiz;
    const float cosS = sp.nx[i] * wix + sp.ny[i] * wiy + sp.nz[i] * wiz;
    const float cosG = sp.gx[i] * wix + sp.gy[i] * wiy + sp.gz[i] * wiz;
    const float tfar = d2 * invD * (1 - 1e-4f);
    const bool groundBlocks = groundBetween(ground, gh, sp.oz[i], wiz, tfar);
    const bool ok = (sp.hit[i] != 0) & (cosS > 0) & (cosG > 0) & (d2 > 0) & !groundBlocks;
    // Lambert + the glossy lobe.
    // (Without a glossy lane in the packet the lobe is 0 everywhere, and x + 0 is x.)
    float spec = 0;
    if constexpr (kSpecular) {
      const float hx = sp.wx[i] + wix, hy = sp.wy[i] + wiy, hz = sp.wz[i] + wiz;
      spec = specularLobe(sp.spec[i], sp.expo[i], halfVectorCosine(sp.nx[i], sp.ny[i], sp.nz[i], hx, hy, hz));
    }
    const float scale = cosS * invD * invD;  // E = I cosθ / d²
    contrib[0][i] = ok ? (sp.ar[i] * kInvPi + spec) * Pr * scale : 0;
    contrib[1][i] = ok ? (sp.ag[i] * kInvPi + spec) * Pg * scale : 0;
    contrib[2][i] = ok ? (sp.ab[i] * kInvPi + spec) * Pb * scale : 0;
    shadow.valid[i] = ok ? -1 : 0;
    shadow.ox[i] = ok ? sp.ox[i] : 0;
    shadow.oy[i] = ok ? sp.oy[i] : 0;
    shadow.oz[i] = ok ? sp.oz[i] : 0;
    shadow.dx[i] = ok ? wix : 0;
    shadow.dy[i] = ok ? wiy : 0;
    shadow.dz[i] = ok ? wiz : 1;
    shadow.tnear[i] = 0;
    shadow.tfar[i] = ok ? tfar : -kInf;
    shadow.time[i] = sp.time[i];
  }
}

void BlockTracer::sampledLight(const Light& light, int li, int k, int depth, const std::uint64_t key[N],
                               const SurfacePacket& sp, RayPacket& shadow, float contrib[3][N]) const {
  for (int i = 0; i < N; ++i) {
    shadow.setInactive(i);
    if (!sp.hit[i]) continue;
    float u1 = 0, u2 = 0;
    if (light.type == LightType::Area) {
      const std::uint64_t h = hashCoords(key[i], static_cast<std::uint64_t>(depth), static_cast<std::uint64_t>(li),
                                         static_cast<std::uint64_t>(k));
      u1 = hashToFloat(h);
      u2 = hashToFloat(mix64(h));
    }
    const LightSample ls = sampleLight(light, glm::vec3(sp.px[i], sp.py[i], sp.pz[i]), u1, u2);
    const float cosS = sp.nx[i] * ls.wi.x + sp.ny[i] * ls.wi.y + sp.nz[i] * ls.wi.z;
    const float cosG = sp.gx[i] * ls.wi.x + sp.gy[i] * ls.wi.y + sp.gz[i] * ls.wi.z;
    if (!(cosS > 0 && cosG > 0) || ls.irradiance == glm::vec3(0) || !finite3(ls.wi.x, ls.wi.y, ls.wi.z)) continue;
    const float tfar = std::isfinite(ls.distance) ? ls.distance * (1 - 1e-4f) : 1e30f;
    if (!(tfar > 0) || !shadowLane(s_, sp, i, ls.wi.x, ls.wi.y, ls.wi.z, tfar, shadow)) continue;
    shadeLane(sp, i, ls.wi.x, ls.wi.y, ls.wi.z, cosS, ls.irradiance * (1.0f / static_cast<float>(light.samples)), contrib);
  }
}

void BlockTracer::trace(RayHitPacket& packet, const float weight[3][N], int depth, const std::uint64_t key[N],
                        float radiance[3][N], PixelSums* first) {
  const RayPacket& rays = packet.ray;
  const HitPacket& hits = packet.hit;
  s_.accel->intersect(packet, depth == 0);
  (depth == 0 ? stats_.cameraRays : stats_.secondaryRays) += static_cast<std::uint64_t>(activeLanes(rays));

  SurfacePacket sp;
  decodeHits(rays, hits, sp);

  // Sky for the rays that hit nothing (not for camera rays on a transparent film: there
  // the sky is what a compositor puts behind the frame).
  const bool skyVisible = depth > 0 || !s_.transparentFilm;
  for (int i = 0; i < N; ++i) {
    const bool sky = skyVisible & (rays.valid[i] != 0) & (sp.hit[i] == 0);
    const glm::vec3 L = s_.background.at(rays.dz[i]);
    radiance[0][i] += sky ? weight[0][i] * L.x : 0.0f;
    radiance[1][i] += sky ? weight[1][i] * L.y : 0.0f;
    radiance[2][i] += sky ? weight[2][i] * L.z : 0.0f;
  }
  // Emitting surfaces are seen, and by mirrors; they light nothing under `direct`.
  if (s_.emissive)
    for (int i = 0; i < N; ++i) {
      const bool hit = sp.hit[i] != 0;
      radiance[0][i] += hit ? weight[0][i] * sp.er[i] : 0.0f;
      radiance[1][i] += hit ? weight[1][i] * sp.eg[i] : 0.0f;
      radiance[2][i] += hit ? weight[2][i] * sp.eb[i] : 0.0f;
    }
  if (first) {
    for (int i = 0; i < N; ++i) {
      if (!sp.hit[i]) continue;
      first->coverage[i] += 1;
      if (!s_.aovs) continue;
      first->nx[i] += sp.nx[i], first->ny[i] += sp.ny[i], first->nz[i] += sp.nz[i];
      first->ar[i] += sp.ar[i], first->ag[i] += sp.ag[i], first->ab[i] += sp.ab[i];
      const float z = sp.t[i] * -(sp.wx[i] * f_.camForward.x + sp.wy[i] * f_.camForward.y + sp.wz[i] * f_.camForward.z);
      if (!(z < first->depth[i])) continue;
      first->depth[i] = z, first->id[i] = sp.id[i];
      if (s_.motionPass) screenMotion(hits, sp, i, first->mu[i], first->mv[i]);
    }
  }

  // Direct light: one shadow packet per light sample, over the lanes that face it.
  alignas(64) float local[3][N];
  for (int i = 0; i < N; ++i) {
    local[0][i] = sp.hit[i] ? s_.ambient.x * sp.ar[i] : 0;
    local[1][i] = sp.hit[i] ? s_.ambient.y * sp.ag[i] : 0;
    local[2][i] = sp.hit[i] ? s_.ambient.z * sp.ab[i] : 0;
  }
  for (size_t li = 0; li < s_.lights.size(); ++li) {
    const Light& light = s_.lights[li];
    for (int k = 0; k < light.samples; ++k) {
      RayPacket shadow;
      alignas(64) float contrib[3][N];
      if (light.type == LightType::Point && sp.anySpecular) pointLight<true>(light, sp, shadow, contrib);
      else if (light.type == LightType::Point) pointLight<false>(light, sp, shadow, contrib);
      else sampledLight(light, static_cast<int>(li), k, depth, key, sp, shadow, contrib);
      const int active = activeLanes(shadow);
      if (active == 0) continue;
      bool blocked[N];
      s_.accel->occluded(shadow, blocked);
      stats_.shadowRays += static_cast<std::uint64_t>(active);
      for (int i = 0; i < N; ++i)
        if (shadow.valid[i] && !blocked[i])
          for (int c = 0; c < 3; ++c) local[c][i] += contrib[c][i];
    }
  }

  for (int i = 0; i < N; ++i) {
    const float keep = sp.hit[i] ? 1 - sp.refl[i] : 0;
    for (int c = 0; c < 3; ++c) radiance[c][i] += weight[c][i] * keep * local[c][i];
  }

  // Mirror reflection: the lanes on reflective surfaces continue as one packet.
  bool reflective = false;
  for (int i = 0; i < N; ++i) reflective |= sp.hit[i] && sp.refl[i] > 0;
  if (!reflective || depth >= s_.maxDepth) return;
  RayHitPacket nextPacket;
  RayPacket& next = nextPacket.ray;
  alignas(64) float nextWeight[3][N];
  bool any = false;
  for (int i = 0; i < N; ++i) {
    next.setInactive(i);
    // Inactive lanes carry weight 0: the next bounce multiplies every lane's weight (by a
    // zero where there is no surface), and stack garbage could be a NaN.
    for (int c = 0; c < 3; ++c) nextWeight[c][i] = 0;
    if (!sp.hit[i]) continue;
    const float refl = sp.refl[i];
    if (refl <= 0) continue;
    const float dx = -sp.wx[i], dy = -sp.wy[i], dz = -sp.wz[i];
    const float dn = 2 * (dx * sp.nx[i] + dy * sp.ny[i] + dz * sp.nz[i]);
    glm::vec3 r(dx - dn * sp.nx[i], dy - dn * sp.ny[i], dz - dn * sp.nz[i]);
    r = glm::normalize(r);
    if (r.x * sp.gx[i] + r.y * sp.gy[i] + r.z * sp.gz[i] <= 0 || !finite3(r.x, r.y, r.z)) continue;
    next.valid[i] = -1;
    next.ox[i] = sp.ox[i], next.oy[i] = sp.oy[i], next.oz[i] = sp.oz[i];
    next.dx[i] = r.x, next.dy[i] = r.y, next.dz[i] = r.z;
    next.tnear[i] = 0;
    next.tfar[i] = kInf;
    next.time[i] = sp.time[i];
    for (int c = 0; c < 3; ++c) nextWeight[c][i] = weight[c][i] * refl;
    any = true;
  }
  if (any) trace(nextPacket, nextWeight, depth + 1, key, radiance, nullptr);
}

}  // namespace

void traceBlock(const TracerScene& s, const FrameData& f, int bx, int by, Framebuffer& fb, FrameStats& stats) {
  const int W = s.width, H = s.height, S = s.samples;
  BlockTracer tracer(s, f, stats);
  PixelSums sums;
  int pixel[N];
  float shiftX[N], shiftY[N], baseX[N], baseY[N];
  std::uint64_t pixelKey[N];
  for (int i = 0; i < N; ++i) {
    sums.depth[i] = kInf;
    const int x = bx + i % kBlock, y = by + i / kBlock;
    pixel[i] = (x < W && y < H) ? y * W + x : -1;
    baseX[i] = static_cast<float>(x);
    baseY[i] = static_cast<float>(y);
    // A per-pixel toroidal shift of the shared stratified pattern.
    pixelKey[i] = hashCoords(s.seed, static_cast<std::uint64_t>(f.frame), static_cast<std::uint64_t>(pixel[i]));
    shiftX[i] = hashToFloat(pixelKey[i]);
    shiftY[i] = hashToFloat(mix64(pixelKey[i]));
  }
  // The camera per lane: the frame's, or (motion blur with a moving camera) interpolated
  // at each sample's shutter time. The same arithmetic either way.
  alignas(64) float cpx[N], cpy[N], cpz[N], cfx[N], cfy[N], cfz[N], crx[N], cry[N], crz[N], cux[N], cuy[N], cuz[N];
  alignas(64) float ctan[N], caperture[N], cfocus[N], ctime[N];
  auto setLaneCamera = [&](int i, const CameraStep& c) {
    cpx[i] = c.position.x, cpy[i] = c.position.y, cpz[i] = c.position.z;
    cfx[i] = c.forward.x, cfy[i] = c.forward.y, cfz[i] = c.forward.z;
    crx[i] = c.right.x, cry[i] = c.right.y, crz[i] = c.right.z;
    cux[i] = c.up.x, cuy[i] = c.up.y, cuz[i] = c.up.z;
    ctan[i] = c.tanHalfFov, caperture[i] = c.aperture, cfocus[i] = c.focusDistance;
  };
  const CameraStep frameCamera{f.camPos, f.camForward, f.camRight, f.camUp, f.tanHalfFov, f.aperture, f.focusDistance};
  bool lens = f.aperture > 0;
  for (const CameraStep& c : f.cameraSteps) lens |= c.aperture > 0;
  const bool cameraMoves = f.cameraSteps.size() > 1;
  // The lanes are read by the lens and by a moving camera only (then set per sample).
  if (lens && !cameraMoves)
    for (int i = 0; i < N; ++i) setLaneCamera(i, frameCamera);
  for (int i = 0; i < N; ++i) ctime[i] = 0;
  // Shutter times: one stratified pattern, under a per-pixel shift and rotation of the
  // sample index (so that time is not tied to the pixel pattern's order).
  float timeShift[N] = {};
  std::uint64_t timeRotation[N] = {};
  if (f.shutterOpen)
    for (int i = 0; i < N; ++i) {
      const std::uint64_t timeKey = mix64(pixelKey[i] ^ 0x74696d65ull);  // "time"
      timeShift[i] = hashToFloat(timeKey);
      timeRotation[i] = timeKey >> 32;
    }
  alignas(64) float one[3][N];
  for (int c = 0; c < 3; ++c)
    for (int i = 0; i < N; ++i) one[c][i] = 1;
  for (int sIdx = 0; sIdx < S; ++sIdx) {
    RayHitPacket camPacket;
    RayPacket& cam = camPacket.ray;
    alignas(64) float radiance[3][N] = {};
    std::uint64_t key[N] = {};
    const glm::vec2 base = s.samplePattern[static_cast<size_t>(sIdx)];
    // Keys for the sample's random numbers; only sampled (area) lights draw any.
    if (s.randomLights)
      for (int i = 0; i < N; ++i) key[i] = hashCoords(pixelKey[i], static_cast<std::uint64_t>(sIdx));
    if (f.shutterOpen) {
      for (int i = 0; i < N; ++i) {
        float t = s.timePattern[static_cast<size_t>((static_cast<std::uint64_t>(sIdx) + timeRotation[i]) % static_cast<std::uint64_t>(S))] + timeShift[i];
        t -= static_cast<float>(static_cast<int>(t));
        ctime[i] = t;
      }
      if (cameraMoves) {
        const int n = static_cast<int>(f.cameraSteps.size()) - 1;
        for (int i = 0; i < N; ++i) {
          const float x = ctime[i] * static_cast<float>(n);
          const int k = std::min(static_cast<int>(x), n - 1);
          const float u = x - static_cast<float>(k);
          const CameraStep &a = f.cameraSteps[static_cast<size_t>(k)], &b = f.cameraSteps[static_cast<size_t>(k + 1)];
          auto lerp = [u](float p, float q) { return p + (q - p) * u; };
          cpx[i] = lerp(a.position.x, b.position.x), cpy[i] = lerp(a.position.y, b.position.y), cpz[i] = lerp(a.position.z, b.position.z);
          cfx[i] = lerp(a.forward.x, b.forward.x), cfy[i] = lerp(a.forward.y, b.forward.y), cfz[i] = lerp(a.forward.z, b.forward.z);
          crx[i] = lerp(a.right.x, b.right.x), cry[i] = lerp(a.right.y, b.right.y), crz[i] = lerp(a.right.z, b.right.z);
          cux[i] = lerp(a.up.x, b.up.x), cuy[i] = lerp(a.up.y, b.up.y), cuz[i] = lerp(a.up.z, b.up.z);
          ctan[i] = lerp(a.tanHalfFov, b.tanHalfFov), caperture[i] = lerp(a.aperture, b.aperture), cfocus[i] = lerp(a.focusDistance, b.focusDistance);
        }
      }
    }
    // Straight-line lane arithmetic, so that the compiler vectorises it; a camera that
    // holds still is read as loop constants (the same values: the same bits).
    auto pinholeRays = [&](auto laneCamera) {
      constexpr bool kLanes = decltype(laneCamera)::value;
      for (int i = 0; i < N; ++i) {
        const float tanHalf = kLanes ? ctan[i] : frameCamera.tanHalfFov;
        const float fx = kLanes ? cfx[i] : frameCamera.forward.x, fy = kLanes ? cfy[i] : frameCamera.forward.y,
                    fz = kLanes ? cfz[i] : frameCamera.forward.z;
        const float rx = kLanes ? crx[i] : frameCamera.right.x, ry = kLanes ? cry[i] : frameCamera.right.y,
                    rz = kLanes ? crz[i] : frameCamera.right.z;
        const float ux = kLanes ? cux[i] : frameCamera.up.x, uy = kLanes ? cuy[i] : frameCamera.up.y, uz = kLanes ? cuz[i] : frameCamera.up.z;
        float jx = base.x + shiftX[i], jy = base.y + shiftY[i];
        jx -= static_cast<float>(static_cast<int>(jx));  // jx in [0, 2): wrap to [0, 1)
        jy -= static_cast<float>(static_cast<int>(jy));
        const float sx = 2 * tanHalf * f.aspect / static_cast<float>(W), sy = 2 * tanHalf / static_cast<float>(H);
        const float ox = tanHalf * f.aspect, oy = tanHalf;
        const float x = (baseX[i] + jx) * sx - ox;
        const float y = oy - (baseY[i] + jy) * sy;
        const float dx = fx + x * rx + y * ux;
        const float dy = fy + x * ry + y * uy;
        const float dz = fz + x * rz + y * uz;
        const float inv = 1.0f / std::sqrt(dx * dx + dy * dy + dz * dz);
        cam.valid[i] = -1;
        cam.ox[i] = kLanes ? cpx[i] : frameCamera.position.x;
        cam.oy[i] = kLanes ? cpy[i] : frameCamera.position.y;
        cam.oz[i] = kLanes ? cpz[i] : frameCamera.position.z;
        cam.dx[i] = dx * inv;
        cam.dy[i] = dy * inv;
        cam.dz[i] = dz * inv;
        cam.tnear[i] = 0;
        cam.tfar[i] = kInf;
        cam.time[i] = ctime[i];
      }
    };
    if (cameraMoves) pinholeRays(std::true_type{});
    else pinholeRays(std::false_type{});
    if (lens) {
      // A thin lens: each sample leaves a point of the lens (stratified by the same
      // pattern, under its own per-pixel shift and rotation of the sample index) towards
      // the point where its pinhole ray meets the plane in focus. A pinhole camera never
      // runs this, so its frames keep their bytes.
      for (int i = 0; i < N; ++i) {
        const float R = caperture[i], focus = cfocus[i];
        const float px = cpx[i], py = cpy[i], pz = cpz[i];
        const float fx = cfx[i], fy = cfy[i], fz = cfz[i];
        const float rx = crx[i], ry = cry[i], rz = crz[i], ux = cux[i], uy = cuy[i], uz = cuz[i];
        const std::uint64_t lensKey = mix64(pixelKey[i] ^ 0x6c656e73ull);  // "lens"
        const glm::vec2 lb = s.samplePattern[static_cast<size_t>((static_cast<std::uint64_t>(sIdx) + (lensKey >> 32)) % static_cast<std::uint64_t>(S))];
        float lu = lb.x + hashToFloat(lensKey), lv = lb.y + hashToFloat(mix64(lensKey));
        lu -= static_cast<float>(static_cast<int>(lu));
        lv -= static_cast<float>(static_cast<int>(lv));
        // Shirley and Chiu's concentric map of the square onto the unit disc.
        const float a = 2 * lu - 1, b = 2 * lv - 1;
        float lx = 0, ly = 0;
        if (a != 0 || b != 0) {
          const bool wide = std::abs(a) > std::abs(b);
          const float r = wide ? a : b, phi = wide ? 0.785398163f * (b / a) : 1.570796327f - 0.785398163f * (a / b);
          lx = r * std::cos(phi), ly = r * std::sin(phi);
        }
        const float ox0 = px + R * (lx * rx + ly * ux), oy0 = py + R * (lx * ry + ly * uy), oz0 = pz + R * (lx * rz + ly * uz);
        // The pinhole ray meets the focus plane at distance `focus` along forward.
        const float along = focus / (cam.dx[i] * fx + cam.dy[i] * fy + cam.dz[i] * fz);
        const float tx = px + cam.dx[i] * along - ox0, ty = py + cam.dy[i] * along - oy0, tz = pz + cam.dz[i] * along - oz0;
        const float inv = 1.0f / std::sqrt(tx * tx + ty * ty + tz * tz);
        cam.ox[i] = ox0, cam.oy[i] = oy0, cam.oz[i] = oz0;
        cam.dx[i] = tx * inv, cam.dy[i] = ty * inv, cam.dz[i] = tz * inv;
      }
    }
    for (int i = 0; i < N; ++i)
      if (pixel[i] < 0) cam.setInactive(i);  // past the right or bottom edge
    tracer.trace(camPacket, one, 0, key, radiance, &sums);
    for (int i = 0; i < N; ++i) {
      sums.r[i] += radiance[0][i];
      sums.g[i] += radiance[1][i];
      sums.b[i] += radiance[2][i];
    }
  }
  const float inv = 1.0f / static_cast<float>(S);
  for (int i = 0; i < N; ++i) {
    if (pixel[i] < 0) continue;
    const size_t p = static_cast<size_t>(pixel[i]);
    fb.rgba[4 * p + 0] = sums.r[i] * inv;
    fb.rgba[4 * p + 1] = sums.g[i] * inv;
    fb.rgba[4 * p + 2] = sums.b[i] * inv;
    fb.rgba[4 * p + 3] = s.transparentFilm ? sums.coverage[i] * inv : 1.0f;
    if (!fb.depth.empty()) fb.depth[p] = sums.depth[i];
    if (!fb.normal.empty()) fb.normal[3 * p] = sums.nx[i] * inv, fb.normal[3 * p + 1] = sums.ny[i] * inv, fb.normal[3 * p + 2] = sums.nz[i] * inv;
    if (!fb.albedo.empty()) fb.albedo[3 * p] = sums.ar[i] * inv, fb.albedo[3 * p + 1] = sums.ag[i] * inv, fb.albedo[3 * p + 2] = sums.ab[i] * inv;
    if (!fb.id.empty()) fb.id[p] = sums.id[i];
    if (!fb.motion.empty()) fb.motion[2 * p] = sums.mu[i], fb.motion[2 * p + 1] = sums.mv[i];
  }
}

}  // namespace spindle::SPINDLE_KERNEL_NS
