#pragma once
// What a packet of rays hit, decoded for shading: positions, normals facing the ray,
// materials, one lane per ray. Shared by the integrators (direct_integrator.cpp,
// path_integrator.cpp), which are compiled once per instruction set, each build in its
// own namespace (CMakeLists.txt); so is this code (surface_decode.cpp).
#include <cmath>
#include <cstdint>
#include <type_traits>

#include "trace/bsdf.h"
#include "trace/frame_data.h"
#include "trace/lane_math.h"
#include "trace/ray_packet.h"
#include "trace/tracer_scene.h"
#include "spindle/trace/renderer.h"

namespace spindle::SPINDLE_KERNEL_NS {

/// The surfaces a packet hit, one lane per ray, normals facing the incoming ray.
struct alignas(64) SurfacePacket {
  float px[N], py[N], pz[N];
  float nx[N], ny[N], nz[N];  // shading normal
  float gx[N], gy[N], gz[N];  // geometric normal
  float ox[N], oy[N], oz[N];  // shadow/mirror ray origin: p nudged off the surface
  float wx[N], wy[N], wz[N];  // towards the viewer (-ray direction)
  float ar[N], ag[N], ab[N];  // the base albedo (the albedo pass)
  float er[N], eg[N], eb[N];  // emission (filled only when the scene has some)
  // The closure at each lane (bsdf.h's SurfaceLane, setupClosure), lobe by lobe.
  float kd[3][N], sigma[N], dE0[N], dMean[N];
  float ks[3][N], kt[3][N], km[3][N], f0[3][N], fb[3][N], kc[N];
  float alpha[N], eta[N], alphaC[N], etaC[N];
  float pd[N], ps[N], pm[N], pp[N], pass[N];
  std::int32_t thin[N];
  float rough[3][N];   // the albedo of the non-delta lobes at μo (setupClosure)
  float absorb[3][N];  // what the medium let through on the way here (Beer-Lambert inside a solid; else 1); set only where anyAbsorb
  float t[N], id[N];
  std::int32_t material[N];  // the material index (0 where nothing was hit)
  float time[N];  // the ray's shutter time: shadow and mirror rays see the scene then too
  std::int32_t hit[N];  // 1: a surface, 0: sky or an inactive lane
  std::int32_t inside[N];  // the ray reached the surface from inside its solid
  // Over the packet, so that whole loops can be skipped: a surface hit, an active ray
  // that hit nothing (the sky); the lobes its lanes have (LobeBits: rough lobes that
  // light sampling reaches), a delta lobe (the direct integrator's chains), absorption.
  bool anyHit, anyMiss, anyDelta, anyAbsorb;
  unsigned lobes;
  /// Lean (TracerScene::leanClosures, and no lane has a delta lobe or lobes beyond
  /// kClassicLobes): of the closure only kd, rough, pass, thin and the albedo (rough
  /// and the albedo not where `lambert`), and with kLobeSpecular ks, alpha and eta are
  /// written: what lightLane reads. Whoever reads more (laneOf: the chains, the path
  /// integrator, the environment's samples) meets only packets that are not lean.
  bool lean;
  /// Every lane's closure is Lambert's lobe alone (a lean packet of the ground and the
  /// sky): its rough albedo and base albedo are kd, and `rough`, ar, ag and ab are not
  /// written (read them through roughOf and albedoOf).
  bool lambert;
};

/// The albedo of lane closures' non-delta lobes (SurfacePacket::rough), wherever it is held.
SPINDLE_LANE const float (&roughOf(const SurfacePacket& sp))[3][N] { return sp.lambert ? sp.kd : sp.rough; }
/// Lane i's base albedo (the albedo pass) in channel c.
SPINDLE_LANE float albedoOf(const SurfacePacket& sp, int c, int i) {
  return sp.lambert ? sp.kd[c][i] : (c == 0 ? sp.ar : c == 1 ? sp.ag : sp.ab)[i];
}

/// Which of a closure's fields a packet holds (storeClosure): all; those light sampling
/// reads for the diffuse and rough dielectric lobes; for the diffuse lobe alone.
enum ClosureFields : int { kFieldsFull, kFieldsClassic, kFieldsDiffuse };
/// f(kFields) with `fields` as a compile-time constant (std::integral_constant).
template <class F>
SPINDLE_LANE void withClosureFields(int fields, F&& f) {
  if (fields == kFieldsFull) f(std::integral_constant<int, kFieldsFull>{});
  else if (fields == kFieldsClassic) f(std::integral_constant<int, kFieldsClassic>{});
  else f(std::integral_constant<int, kFieldsDiffuse>{});
}

/// f(std::true_type) where `all`, else f(std::false_type): a lane loop's branch between
/// storing every lane and selecting some, outside the loop (GCC does not always unswitch it).
template <class F>
SPINDLE_LANE void withAll(bool all, F&& f) {
  if (all) f(std::true_type{});
  else f(std::false_type{});
}

/// Lane i's surface as the BSDF sees it (bsdf.h).
SPINDLE_LANE SurfaceLane laneOf(const SurfacePacket& sp, int i) {
  SurfaceLane s;
  s.n = {sp.nx[i], sp.ny[i], sp.nz[i]}, s.ng = {sp.gx[i], sp.gy[i], sp.gz[i]}, s.wo = {sp.wx[i], sp.wy[i], sp.wz[i]};
  for (int c = 0; c < 3; ++c) {
    s.kd[c] = sp.kd[c][i], s.ks[c] = sp.ks[c][i], s.kt[c] = sp.kt[c][i];
    s.km[c] = sp.km[c][i], s.f0[c] = sp.f0[c][i], s.fb[c] = sp.fb[c][i];
  }
  s.sigma = sp.sigma[i], s.dE0 = sp.dE0[i], s.dMean = sp.dMean[i], s.kc = sp.kc[i];
  s.alpha = sp.alpha[i], s.eta = sp.eta[i], s.alphaC = sp.alphaC[i], s.etaC = sp.etaC[i];
  s.pd = sp.pd[i], s.ps = sp.ps[i], s.pm = sp.pm[i], s.pp = sp.pp[i], s.pass = sp.pass[i];
  s.thin = sp.thin[i];
  return s;
}

/// Lane i's surface as light sampling's BSDF value (evalBsdf<kLobes>'s fcos, not its
/// density) reads it: for the diffuse and rough dielectric lobes the fields a lean packet
/// holds (the others 0), for other lobes laneOf's.
template <unsigned kLobes>
SPINDLE_LANE SurfaceLane lightLane(const SurfacePacket& sp, int i) {
  if constexpr ((kLobes & ~unsigned{kClassicLobes}) != 0) {
    return laneOf(sp, i);
  } else {
    SurfaceLane s{};
    s.n = {sp.nx[i], sp.ny[i], sp.nz[i]}, s.ng = {sp.gx[i], sp.gy[i], sp.gz[i]}, s.wo = {sp.wx[i], sp.wy[i], sp.wz[i]};
    for (int c = 0; c < 3; ++c) s.kd[c] = sp.kd[c][i];
    if constexpr ((kLobes & kLobeSpecular) != 0) {
      for (int c = 0; c < 3; ++c) s.ks[c] = sp.ks[c][i];
      s.alpha = sp.alpha[i], s.eta = sp.eta[i], s.thin = sp.thin[i];
    }
    return s;
  }
}

/// Lane i's closure (setupClosure) into the packet where `sel` (always, kAll: a packet of
/// one material); elsewhere the lane keeps what it has. kFields: which fields
/// (ClosureFields; the arithmetic of the others is then left out too).
/// (materialLanes' path for packets of the ground alone writes kFieldsDiffuse's fields
/// itself: a change to them goes there too.)
template <bool kAll, int kFields = kFieldsFull>
SPINDLE_LANE void storeClosure(bool sel, const SurfaceLane& c, const float rough[3], int i, SurfacePacket& __restrict sp) {
  auto put = [&](float& to, float v) SPINDLE_LANE_LAMBDA { to = kAll ? v : selectF(sel, v, to); };
  constexpr bool kFull = kFields == kFieldsFull, kSpecular = kFields != kFieldsDiffuse;
  for (int k = 0; k < 3; ++k) {
    put(sp.kd[k][i], c.kd[k]), put(sp.rough[k][i], rough[k]);
    if constexpr (kSpecular) put(sp.ks[k][i], c.ks[k]);
    if constexpr (kFull) put(sp.kt[k][i], c.kt[k]), put(sp.km[k][i], c.km[k]), put(sp.f0[k][i], c.f0[k]), put(sp.fb[k][i], c.fb[k]);
  }
  if constexpr (kSpecular) put(sp.alpha[i], c.alpha), put(sp.eta[i], c.eta);
  if constexpr (kFull) {
    put(sp.sigma[i], c.sigma), put(sp.dE0[i], c.dE0), put(sp.dMean[i], c.dMean), put(sp.kc[i], c.kc);
    put(sp.alphaC[i], c.alphaC), put(sp.etaC[i], c.etaC);
    put(sp.pd[i], c.pd), put(sp.ps[i], c.ps), put(sp.pm[i], c.pm), put(sp.pp[i], c.pp);
  }
  put(sp.pass[i], c.pass);
  sp.thin[i] = (kAll | sel) ? c.thin : sp.thin[i];
  put(sp.ar[i], c.f0[0]), put(sp.ag[i], c.f0[1]), put(sp.ab[i], c.f0[2]);
}

inline int activeLanes(const RayPacket& p) {
  int n = 0;
  for (int i = 0; i < N; ++i) n += p.valid[i] != 0;
  return n;
}

/// Fills lane i of a packet of rays from lane i's surface along (dx, dy, dz) as far as
/// tfar, or makes it inactive (the values RayPacket::setInactive gives). In selects, so
/// that the lane loops that call it vectorise.
/// kBeyond = false: the caller's active lanes all leave on the viewer's side (light
/// sampling of lobes that only reflect: their value is 0 below the geometric surface).
template <bool kBeyond = true>
SPINDLE_LANE void rayLane(const SurfacePacket& sp, int i, bool active, float dx, float dy, float dz, float tfar,
                                   RayPacket& rays) {
  rays.valid[i] = active ? -1 : 0;
  // From the side the ray leaves to: the viewer's (o), or beyond the surface (2p - o).
  const bool beyond = kBeyond && dx * sp.gx[i] + dy * sp.gy[i] + dz * sp.gz[i] < 0;
  const float ox = selectF(beyond, 2 * sp.px[i] - sp.ox[i], sp.ox[i]), oy = selectF(beyond, 2 * sp.py[i] - sp.oy[i], sp.oy[i]);
  const float oz = selectF(beyond, 2 * sp.pz[i] - sp.oz[i], sp.oz[i]);
  rays.ox[i] = selectF(active, ox, 0.0f), rays.oy[i] = selectF(active, oy, 0.0f);
  rays.oz[i] = selectF(active, oz, 0.0f);
  rays.dx[i] = selectF(active, dx, 0.0f), rays.dy[i] = selectF(active, dy, 0.0f), rays.dz[i] = selectF(active, dz, 1.0f);
  rays.tnear[i] = 0;
  rays.tfar[i] = selectF(active, tfar, -kInf);
  rays.time[i] = sp.time[i];
}

/// Fills lane i of the next bounce's packet: from lane i's surface along (dx, dy, dz).
inline void bounceLane(const SurfacePacket& sp, int i, float dx, float dy, float dz, RayPacket& next) {
  rayLane(sp, i, true, dx, dy, dz, kInf, next);
}

/// Casts a packet of shadow rays, of which `cast` lanes are active, and adds the
/// contribution of each lane that reaches its light to `sum`. One definition for both
/// integrators.
inline void addUnblocked(const EmbreeAccel& accel, RayPacket& shadow, int cast, const float contrib[3][N], float sum[3][N],
                         FrameStats& stats) {
  if (cast == 0) return;  // (nothing to add where every lane is blocked or inactive)
  std::int32_t blocked[N];
  accel.occluded(shadow, blocked);
  stats.shadowRays += static_cast<std::uint64_t>(cast);
  // In selects, so that it vectorises: +0 where blocked, the same bits (a sum that starts
  // at +0 never becomes -0).
  for (int i = 0; i < N; ++i) {
    const bool add = (shadow.valid[i] != 0) & (blocked[i] == 0);
    sum[0][i] += selectF(add, contrib[0][i], 0.0f);
    sum[1][i] += selectF(add, contrib[1][i], 0.0f);
    sum[2][i] += selectF(add, contrib[2][i], 0.0f);
  }
}

/// addUnblocked for shadow rays that pass some surfaces (TracerScene::shadowsThrough):
/// closest hits, one surface after another; a surface dims the lane by what its material
/// lets through (under `direct`, Material::shadowSolid or shadowSheet: cut-outs and
/// glass; under `path`, shadowCutout: cut-outs only), blocks it where that is nothing
/// (and the ground always), and the ray goes on from just past it.
inline void addThrough(const TracerScene& s, const FrameData& f, bool direct, RayPacket& shadow, int cast, float contrib[3][N],
                       float sum[3][N], FrameStats& stats) {
  if (cast == 0) return;
  stats.shadowRays += static_cast<std::uint64_t>(cast);  // (a lane is one shadow ray, however many surfaces it passes)
  RayHitPacket p;
  p.ray = shadow;
  std::int32_t open[N];
  for (int i = 0; i < N; ++i) open[i] = shadow.valid[i] != 0;
  constexpr int kMaxSurfaces = 16;  // (then the lane counts as blocked)
  for (int k = 0; k < kMaxSurfaces; ++k) {
    s.accel->intersect(p, false);
    bool more = false;
    for (int i = 0; i < N; ++i) {
      if (!open[i]) continue;
      const unsigned inst = p.hit.instance[i];
      if (inst == kNoHit) {  // reached the light
        for (int ch = 0; ch < 3; ++ch) sum[ch][i] += contrib[ch][i];
        open[i] = 0, p.ray.valid[i] = 0;
        continue;
      }
      const FrameInstance* fi = inst == kGroundHit ? nullptr : &f.instances[inst];
      const Material* m = fi ? &s.materials[static_cast<size_t>(fi->material)] : nullptr;
      const glm::vec3 through = !m ? glm::vec3(0) : !direct ? glm::vec3(m->shadowCutout) : fi->solid != 0 ? m->shadowSolid : m->shadowSheet;
      if (!(through.x > 0 || through.y > 0 || through.z > 0) || k + 1 == kMaxSurfaces) {
        open[i] = 0, p.ray.valid[i] = 0;
        continue;
      }
      for (int ch = 0; ch < 3; ++ch) contrib[ch][i] *= through[ch];
      const float t = p.ray.tfar[i];
      p.ray.tnear[i] = t + 1e-4f * std::max(1.0f, t);
      p.ray.tfar[i] = shadow.tfar[i];
      more = true;
    }
    if (!more) break;
  }
}

/// Turns the accelerator's hits into surfaces: the objects' instances, moving or not, and
/// the ground plane (kGroundHit).
class SurfaceDecoder {
 public:
  SurfaceDecoder(const TracerScene& s, const FrameData& f) : s_(s), f_(f) {}
  void decode(const RayPacket& rays, const HitPacket& hits, SurfacePacket& sp) const;

 private:
  /// What the steps of decode() hand on: per lane, the instance hit (or -1), its shading
  /// normal in object space, its normals in world space, its id and material; the
  /// distinct instances of the packet.
  struct DecodeLanes {
    alignas(64) float nox[N], noy[N], noz[N];
    alignas(64) std::int32_t instOf[N];
    alignas(64) float gw[3][N], nw[3][N], objId[N];
    alignas(64) std::int32_t objMat[N], objSolid[N];
    int distinct[N];
  };
  // The steps are inlined into decode() (SPINDLE_LANE): called apart, each call's entry
  // and exit cost as much as a step's lane loop over a packet of ground.
  /// The interpolated object-space normals; returns the number of distinct instances.
  SPINDLE_LANE int gatherNormals(const RayPacket& rays, const HitPacket& hits, DecodeLanes& __restrict d) const;
  /// The objects' normals in world space, ids and materials, instance by instance.
  SPINDLE_LANE void objectLanes(const RayPacket& rays, const HitPacket& hits, int distinctCount, DecodeLanes& __restrict d) const;
  /// objectLanes for an instance that moves in the shutter: at each lane's time.
  void movingLanes(const RayPacket& rays, const HitPacket& hits, const FrameInstance& fi, std::int32_t id, DecodeLanes& __restrict d) const;
  /// Texture coordinates where a packet hits a material with maps (surface_textures.cpp):
  /// (u, v), the filter's footprint in each, the world-space tangents dP/du and dP/dv.
  struct UvLanes {
    alignas(64) float u[N], v[N], du[N], dv[N];
    alignas(64) float tu[3][N], tv[3][N];
  };
  void uvLanes(const RayPacket& rays, const HitPacket& hits, const DecodeLanes& d, const SurfacePacket& sp, UvLanes& uv) const;
  /// One texture's lookups at the lanes of `mask` (0 elsewhere): three channels (a grey
  /// image's one repeated) into out, linear; with dhdu and dhdv, the first channel's
  /// derivatives in u and v.
  void lookup(const TextureBinding& b, std::uint32_t mask, const UvLanes& uv, float (&out)[3][N], float* dhdu = nullptr,
              float* dhdv = nullptr) const;
  /// The normal or bump maps of the packet's materials: the shading normals perturbed.
  void surfaceMapLanes(const UvLanes& uv, const std::int32_t mat[N], SurfacePacket& __restrict sp) const;
  /// The closures of material k's lanes (`mine`) from their textures' values.
  /// (at, frac: cos θo's place on the curves' axis, tableCoord's; fields: ClosureFields.)
  void texturedClosures(const UvLanes& uv, int k, std::uint32_t mine, const float cosO[N], const std::int32_t at[N], const float frac[N],
                        int fields, SurfacePacket& __restrict sp) const;
  /// What materialLanes hands each material's closure loop: per lane its material (a
  /// lane is material k's where of[i] == k), whether its surface is a sheet (read before
  /// the closures' stores), cos θo and its place on the curves' axis (tableCoord's); the
  /// lanes of sheets, and of sheets with a surface.
  struct ClosureLanes {
    alignas(64) std::int32_t of[N], thinOf[N], at[N];
    alignas(64) float cosO[N], frac[N];
    std::uint32_t sheetLanes, thinMask;
  };
  /// Material k's closures, Lambert's alone or (kParts: setupClosure's parts) any other,
  /// into its lanes (`mine`), or every lane (kAll); the fields kFields (ClosureFields).
  /// Each variant is a function of its own, so that a packet runs only its materials'
  /// code: inlined together, the decoder was ten times its Blinn-Phong size, and missed
  /// in the instruction cache (then the accelerator's code did too).
  template <bool kAll, int kFields>
  void lambertLanes(int k, const ClosureLanes& __restrict c, SurfacePacket& __restrict sp) const;
  template <unsigned kParts, bool kAll, int kFields>
  void closureLanes(int k, std::uint32_t mine, const ClosureLanes& __restrict c, SurfacePacket& __restrict sp) const;
  /// The materials' parameters, and the packet's flags.
  /// (groundOnly: the packet hit no object.)
  SPINDLE_LANE void materialLanes(const RayPacket& rays, const std::int32_t mat[N], const UvLanes* uv, bool groundOnly,
                                  SurfacePacket& __restrict sp) const;
  /// materialLanes' last step: emission, absorption, and the packet's flags.
  SPINDLE_LANE void finishMaterials(const std::int32_t mat[N], std::int32_t flags, std::uint32_t hitMask, std::uint32_t missMask,
                                    SurfacePacket& __restrict sp) const;
  template <bool kObjects>
  SPINDLE_LANE void surfaceLanes(const RayPacket& rays, const HitPacket& hits, const DecodeLanes& d, SurfacePacket& __restrict sp,
                                  std::int32_t* __restrict mat) const;

  const TracerScene& s_;
  const FrameData& f_;
};

}  // namespace spindle::SPINDLE_KERNEL_NS
