// render.integrator: direct (integrator.h). Per surface the camera or a mirror sees: the
// sky where it sees none, emission, ambient light, one shadow ray per light sample (each
// point and directional light once, each area light `samples` times), then the mirror
// bounce, as one packet, to render.max_depth.
#include <cmath>
#include <limits>

#include "trace/integrator.h"
#include "trace/sampling.h"
#include "trace/surface_packet.h"

// Compiled once per instruction set (CMakeLists.txt); each build in its own namespace.
namespace spindle::SPINDLE_KERNEL_NS {

namespace {

// The kernels call no glm function that is not a plain accessor (tests/kernel_symbols.sh).

class DirectIntegrator final : public Integrator {
 public:
  DirectIntegrator(const TracerScene& s, const FrameData& f, FrameStats& st) : s_(s), stats_(st), decoder_(s, f) {}

  void traceSample(RayHitPacket& camera, std::uint32_t sample, const PixelBlock& pixels, float radiance[3][N],
                   FilmBlock& film) override;

 private:
  /// The light `packet` brings back, times `weight`, into radiance; its camera hits to
  /// `film` (depth 0).
  void trace(RayHitPacket& packet, const float weight[3][N], int depth, const std::uint64_t key[N], float radiance[3][N],
             FilmBlock* film);
  template <bool kSpecular>
  void pointLight(const Light& light, const SurfacePacket& sp, RayPacket& shadow, float contrib[3][N]) const;
  void sampledLight(const Light& light, int li, int k, int depth, const std::uint64_t key[N], const SurfacePacket& sp,
                    RayPacket& shadow, float contrib[3][N]) const;

  const TracerScene& s_;
  FrameStats& stats_;
  SurfaceDecoder decoder_;
};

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

template <bool kSpecular>
void DirectIntegrator::pointLight(const Light& light, const SurfacePacket& sp, RayPacket& shadow, float contrib[3][N]) const {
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

void DirectIntegrator::sampledLight(const Light& light, int li, int k, int depth, const std::uint64_t key[N],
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

void DirectIntegrator::traceSample(RayHitPacket& camera, std::uint32_t sample, const PixelBlock& pixels,
                                   float radiance[3][N], FilmBlock& film) {
  // Keys for the sample's random numbers; only sampled (area) lights draw any.
  std::uint64_t key[N] = {};
  if (s_.randomLights)
    for (int i = 0; i < N; ++i) key[i] = hashCoords(pixels.key[i], static_cast<std::uint64_t>(sample));
  alignas(64) float one[3][N];
  for (int c = 0; c < 3; ++c)
    for (int i = 0; i < N; ++i) one[c][i] = 1;
  trace(camera, one, 0, key, radiance, &film);
}

void DirectIntegrator::trace(RayHitPacket& packet, const float weight[3][N], int depth, const std::uint64_t key[N],
                             float radiance[3][N], FilmBlock* film) {
  const RayPacket& rays = packet.ray;
  const HitPacket& hits = packet.hit;
  s_.accel->intersect(packet, depth == 0);
  (depth == 0 ? stats_.cameraRays : stats_.secondaryRays) += static_cast<std::uint64_t>(activeLanes(rays));

  SurfacePacket sp;
  decoder_.decode(rays, hits, sp);

  // Sky for the rays that hit nothing (not for camera rays on a transparent film: there
  // the sky is what a compositor puts behind the frame).
  const bool skyVisible = depth > 0 || !s_.transparentFilm;
  if (sp.anyMiss)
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
  if (film) film->addCameraHits(hits, sp);

  // Direct light: one shadow packet per light sample, over the lanes that face it.
  alignas(64) float local[3][N];
  const float ambR = s_.ambient.x, ambG = s_.ambient.y, ambB = s_.ambient.z;
  for (int i = 0; i < N; ++i) {
    const bool hit = sp.hit[i] != 0;
    local[0][i] = selectF(hit, ambR * sp.ar[i], 0.0f);
    local[1][i] = selectF(hit, ambG * sp.ag[i], 0.0f);
    local[2][i] = selectF(hit, ambB * sp.ab[i], 0.0f);
  }
  for (size_t li = 0; li < s_.lights.size(); ++li) {
    const Light& light = s_.lights[li];
    for (int k = 0; k < light.samples; ++k) {
      RayPacket shadow;
      alignas(64) float contrib[3][N];
      if (light.type == LightType::Point && sp.anySpecular) pointLight<true>(light, sp, shadow, contrib);
      else if (light.type == LightType::Point) pointLight<false>(light, sp, shadow, contrib);
      else sampledLight(light, static_cast<int>(li), k, depth, key, sp, shadow, contrib);
      addUnblocked(*s_.accel, shadow, contrib, local, stats_);
    }
  }

  for (int i = 0; i < N; ++i) {
    const float keep = selectF(sp.hit[i] != 0, 1 - sp.refl[i], 0.0f);
    radiance[0][i] += weight[0][i] * keep * local[0][i];
    radiance[1][i] += weight[1][i] * keep * local[1][i];
    radiance[2][i] += weight[2][i] * keep * local[2][i];
  }

  // Mirror reflection: the lanes on reflective surfaces continue as one packet.
  int reflective = 0;
  if (sp.anyReflective)
    for (int i = 0; i < N; ++i) reflective |= (sp.hit[i] != 0) & (sp.refl[i] > 0);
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
    bounceLane(sp, i, r.x, r.y, r.z, next);
    for (int c = 0; c < 3; ++c) nextWeight[c][i] = weight[c][i] * refl;
    any = true;
  }
  if (any) trace(nextPacket, nextWeight, depth + 1, key, radiance, nullptr);
}

}  // namespace

std::unique_ptr<Integrator> makeDirectIntegrator(const TracerScene& s, const FrameData& f, FrameStats& stats) {
  return std::make_unique<DirectIntegrator>(s, f, stats);
}

}  // namespace spindle::SPINDLE_KERNEL_NS
