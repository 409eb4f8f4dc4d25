// render.integrator: path (integrator.h). Unidirectional path tracing: the lanes of a
// packet bounce together, one packet per bounce (a wavefront of 16 paths), with
// next-event estimation, multiple importance sampling against the BSDF, and Russian
// roulette. Per vertex of a path: the light it reached
// (area lights, the sky, emitting surfaces; weighted by MIS against light sampling), light
// samples (each area light, the emitters, and one of the point and directional lights and
// the sky: pickedLight; weighted against BSDF sampling), then one BSDF sample to go on.
// The lights and the BSDF are lights.h's and bsdf.h's, as the direct integrator's are.
#include <algorithm>
#include <cmath>

#include "trace/bsdf.h"
#include "trace/environment.h"
#include "trace/integrator.h"
#include "trace/lights.h"
#include "trace/sampling.h"
#include "trace/surface_packet.h"

namespace spindle::SPINDLE_KERNEL_NS {

namespace {

/// render.clamp: light from the second bounce on (`indirect`) scaled down so that its
/// largest channel is at most `clamp` (0: off).
SPINDLE_LANE void clampIndirect(float c[3], bool indirect, float clamp) {
  const float m = maxOf(c), k = clamp / m;
  const bool cap = indirect & (clamp > 0) & (m > clamp);
  for (int ch = 0; ch < 3; ++ch) c[ch] = selectF(cap, c[ch] * k, c[ch]);
}

/// The ground's side a point is on (SkySide: lights.h).
SPINDLE_LANE int sideOf(const TracerScene& s, const SurfacePacket& sp, int i) {
  // (kBoth is 0: a product, as a select on a loop-invariant bool does not vectorise)
  return (sp.oz[i] > s.groundHeight ? kAbove : kBelow) * static_cast<int>(s.ground);
}

// Tags of the sample pads (sampling.h), one pad per use and vertex.
constexpr std::uint64_t kPadBsdf = 0x62736466, kPadLight = 0x6c696768, kPadSky = 0x736b79, kPadEmitter = 0x656d6974;

/// The seed of a pad: the pixel's key (already a hash) with the pad's use, vertex and
/// light, mixed once.
inline std::uint64_t padSeed(std::uint64_t key, std::uint64_t tag, int depth, std::uint64_t light = 0) {
  return mix64(key + tag * 0x9e3779b97f4a7c15ull + static_cast<std::uint64_t>(depth) * 0xd1b54a32d192ed03ull +
               light * 0x8cb92ba72f3d8dd7ull);
}

}  // namespace

class PathIntegrator final : public Integrator {
 public:
  PathIntegrator(const TracerScene& s, const FrameData& f, FrameStats& stats);

  void traceSample(RayHitPacket& camera, std::uint32_t sample, const PixelBlock& pixels, float radiance[3][N],
                   FilmBlock& film) override;

 private:
  struct Paths;
  void emitted(const RayPacket& rays, const SurfacePacket& sp, int depth, Paths& p, float radiance[3][N]) const;
  void lightSamples(const SurfacePacket& sp, int depth, std::uint32_t sample, Paths& p, float radiance[3][N]);
  struct LightLanes;
  void pickedLight(const SurfacePacket& sp, int depth, std::uint32_t sample, Paths& p, LightLanes& picks) const;
  /// What pickedLight's steps hand on, per lane: the sky's halves as the lane sees them,
  /// the side of the ground, the estimates' total and the sky's, the pad, the pick.
  struct Pick {
    alignas(64) float up[N], low[N], estSky[N], total[N], u[3][N], picked[N];
    std::int32_t side[N], chosen[N];
  };
  // (What they write is __restrict, and the members they read are copied first, so that
  // their lane loops vectorise: a write that could alias a read keeps a loop scalar.)
  void skyEstimate(const SurfacePacket& sp, Pick& __restrict k) const;
  void lightEstimate(const SurfacePacket& sp, const Light& l, float* __restrict out) const;
  template <unsigned kLobes>
  void lightEstimateWith(const SurfacePacket& sp, const Light& l, float* __restrict out) const;
  void pick(const SurfacePacket& sp, int depth, std::uint32_t sample, Paths& __restrict p, Pick& __restrict k) const;
  void skySample(const Pick& k, LightLanes& __restrict out) const;
  void pickedLightSamples(const SurfacePacket& sp, const Pick& k, LightLanes& __restrict out) const;
  bool scatter(const SurfacePacket& sp, int depth, std::uint32_t sample, Paths& __restrict p, RayPacket& __restrict next) const;
  template <unsigned kLobes>
  bool scatterWith(const SurfacePacket& sp, int depth, std::uint32_t sample, Paths& __restrict p, RayPacket& __restrict next) const;
  /// scatterWith's lane loop: by sampleBsdf, sampleDiffuseBsdf, or sampleBsdf without a
  /// microfacet normal (the packet's lanes all covered: diffuseSamplingCovers,
  /// smoothSamplingCovers).
  enum Sampling { kSampleAny, kSampleDiffuse, kSampleSmooth };
  template <unsigned kLobes, int kSampling>
  bool scatterLanes(const SurfacePacket& sp, const std::uint32_t seed[N], bool roulette, std::uint32_t sample, Paths& __restrict p,
                    RayPacket& __restrict next) const;
  template <class SampleLane>
  void nextEvent(const SurfacePacket& sp, const Paths& p, bool indirect, float n, SampleLane&& sampleLane, float radiance[3][N]);
  template <unsigned kLobes, class SampleLane>
  void nextEventWith(const SurfacePacket& sp, const Paths& p, bool indirect, float n, SampleLane& sampleLane, float radiance[3][N]);

  const TracerScene& s_;
  const FrameData& f_;
  FrameStats& stats_;
  SurfaceDecoder decoder_;
  const SkyLuminance sky_;  // the sky as a light
};


/// Each lane's path so far, and the tangent frame of its current vertex.
struct PathIntegrator::Paths {
  float T[3][N];           // throughput: what the light reaching the current vertex is worth
  std::int32_t alive[N];   // 0 or 1
  float pdf[N];            // the BSDF density of the direction that reached here (0: camera or a delta lobe)
  std::int32_t delta[N];   // reached by the camera or a delta lobe (mirror, refraction): what it meets counts in full
  std::int32_t side[N];    // the side of the ground the last vertex was on
  float skyPick[N];        // the chance that light sampling picked the sky there (pickedLight)
  float etaScale[N];       // the product of η² over the solids' surfaces passed: T · etaScale is the energy carried
  std::int32_t camera[N];  // the camera's ray still, or its way on through cut-outs (the sky: the film's background)
  std::uint64_t key[N];    // the pixel's key: the seeds of its pads
  float tx[N], ty[N], tz[N], bx[N], by[N], bz[N];  // the tangent frame around the shading normal
};

/// A packet's light samples, one per lane, as LightSample's fields (lights.h).
struct PathIntegrator::LightLanes {
  alignas(64) float wx[N], wy[N], wz[N], tfar[N], Li[3][N], pl[N];
  std::int32_t ok[N];
};

PathIntegrator::PathIntegrator(const TracerScene& s, const FrameData& f, FrameStats& stats)
    : s_(s), f_(f), stats_(stats), decoder_(s, f), sky_(skyLuminance(s.background)) {}

void PathIntegrator::traceSample(RayHitPacket& camera, std::uint32_t sample, const PixelBlock& pixels, float radiance[3][N],
                                 FilmBlock& film) {
  Paths p;
  for (int i = 0; i < N; ++i) {
    p.T[0][i] = p.T[1][i] = p.T[2][i] = 1;
    p.alive[i] = camera.ray.valid[i] != 0;
    p.pdf[i] = 0, p.delta[i] = 1, p.side[i] = kBoth, p.skyPick[i] = 1, p.etaScale[i] = 1, p.camera[i] = 1;
    p.key[i] = pixels.key[i];
  }
  RayHitPacket packets[2];
  RayHitPacket* packet = &camera;
  for (int depth = 0;; ++depth) {
    s_.accel->intersect(*packet, depth == 0);
    (depth == 0 ? stats_.cameraRays : stats_.secondaryRays) += static_cast<std::uint64_t>(activeLanes(packet->ray));
    SurfacePacket sp;
    decoder_.decode(packet->ray, packet->hit, sp);
    if (depth == 0) film.addCameraHits(packet->hit, sp);
    if (sp.anyAbsorb)  // the way here ran inside an absorbing solid
      for (int c = 0; c < 3; ++c)
        for (int i = 0; i < N; ++i) p.T[c][i] *= sp.absorb[c][i];
    emitted(packet->ray, sp, depth, p, radiance);
    // The last ray goes out for the light it meets only (max_depth + 1 scattering events).
    if (depth > s_.maxDepth) return;
    std::int32_t any = 0;
    for (int i = 0; i < N; ++i) {
      p.alive[i] = p.alive[i] & (sp.hit[i] != 0);
      any |= p.alive[i];
      const Basis frame = basisAround(V3{sp.nx[i], sp.ny[i], sp.nz[i]});
      p.tx[i] = frame.t.x, p.ty[i] = frame.t.y, p.tz[i] = frame.t.z;
      p.bx[i] = frame.b.x, p.by[i] = frame.b.y, p.bz[i] = frame.b.z;
    }
    if (!any) return;
    lightSamples(sp, depth, sample, p, radiance);
    RayHitPacket& next = packets[depth & 1];
    if (!scatter(sp, depth, sample, p, next.ray)) return;
    packet = &next;
  }
}

void PathIntegrator::emitted(const RayPacket& rays, const SurfacePacket& sp, int depth, Paths& p, float radiance[3][N]) const {
  // Light from the second bounce on is "indirect", what render.clamp caps.
  const bool indirect = depth >= 2;
  const float clamp = s_.clamp;
  const LightSampling mode = s_.lightSampling;
  // The weight of what BSDF sampling found, against light sampling's density pl there.
  const float misOf = mode == LightSampling::Light ? 0.0f : 1.0f;  // when not the power heuristic
  auto weight = [&](int i, float pl) SPINDLE_LANE_LAMBDA {
    const float mis = selectF(mode == LightSampling::Mis, powerHeuristic(p.pdf[i], pl), misOf);
    return selectF((p.delta[i] != 0) | !(pl > 0), 1.0f, mis);  // light sampling cannot find it: in full
  };
  // Each lane's lights in one order (area lights, then the sky or the surface it hit),
  // for the same sums however the loops run.
  // Area lights are not in Embree and block nothing: a ray passes through them.
  if (depth > 0)
    for (const Light& l : s_.lights) {
      if (l.type != LightType::Area) continue;
      const float n = depth == 1 ? static_cast<float>(l.samples) : 1.0f;  // the shadow rays it had
      for (int i = 0; i < N; ++i) {
        const V3 o{rays.ox[i], rays.oy[i], rays.oz[i]}, d{rays.dx[i], rays.dy[i], rays.dz[i]};
        float t, pl;
        if (!p.alive[i] || !hitArea(l, o, d, sp.hit[i] ? sp.t[i] : kInf, t, pl)) continue;
        const float w = weight(i, n * pl);
        float c[3] = {p.T[0][i] * l.radiance.x * w, p.T[1][i] * l.radiance.y * w, p.T[2][i] * l.radiance.z * w};
        clampIndirect(c, indirect, clamp);
        for (int ch = 0; ch < 3; ++ch) radiance[ch][i] += c[ch];
      }
    }
  // The sky (not for camera rays on a transparent film: the compositor's background).
  const bool transparent = s_.transparentFilm;
  const Background sky = s_.background;
  alignas(64) float fromSky[3][N];  // then added: radiance may alias nothing it reads
  if (const EnvironmentMap* env = s_.environment) {  // the environment map in place of the sky
    // Seen (the camera's ray, or a delta lobe's: light sampling cannot find it) the map is
    // interpolated; as light it is its pixels, as light sampling draws them. Nothing where
    // no lane left the scene (a packet of surfaces); else straight loops over every lane:
    // the map's (u, v) once, its pixel and density where some lane is lit by it, then
    // where some lane sees it, the interpolation.
    std::int32_t anySeen = 0, anyLit = 0, anyMiss = 0;
    for (int i = 0; i < N; ++i) {
      const bool miss = (p.alive[i] != 0) & (sp.hit[i] == 0) & !(transparent & (p.camera[i] != 0));
      const bool seen = (depth == 0) | (p.delta[i] != 0);
      anyMiss |= miss;
      anySeen |= miss & seen;
      anyLit |= miss & !seen;
    }
    alignas(64) float L[3][N] = {}, pdf[N] = {}, u[N], v[N];
    if (anyMiss)
      for (int i = 0; i < N; ++i) environmentUv(*env, rays.dx[i], rays.dy[i], rays.dz[i], u[i], v[i]);
    if (anyLit)
      for (int i = 0; i < N; ++i) {
        const EnvironmentHit e = environmentHitAt(*env, u[i], v[i], rays.dz[i], false);
        L[0][i] = e.L.x, L[1][i] = e.L.y, L[2][i] = e.L.z, pdf[i] = e.pdf;
      }
    if (anySeen)
      for (int i = 0; i < N; ++i) {
        if (!((depth == 0) | (p.delta[i] != 0))) continue;
        const glm::vec3 e = environmentAt(*env, u[i], v[i]);
        L[0][i] = e.x, L[1][i] = e.y, L[2][i] = e.z;
      }
    for (int i = 0; i < N; ++i) {
      const bool miss = (p.alive[i] != 0) & (sp.hit[i] == 0) & !(transparent & (p.camera[i] != 0));
      const bool seen = (depth == 0) | (p.delta[i] != 0);
      const float w = seen ? 1.0f : weight(i, p.skyPick[i] * pdf[i]);
      float c[3] = {p.T[0][i] * L[0][i] * w, p.T[1][i] * L[1][i] * w, p.T[2][i] * L[2][i] * w};
      clampIndirect(c, indirect, clamp);
      for (int ch = 0; ch < 3; ++ch) fromSky[ch][i] = selectF(miss & anyMiss, c[ch], 0.0f);
    }
  } else
  for (int i = 0; i < N; ++i) {
    const bool miss = (p.alive[i] != 0) & (sp.hit[i] == 0) & !(transparent & (p.camera[i] != 0));
    const float dz = rays.dz[i];
    const glm::vec3 L = sky.at(dz);
    const float w = selectF(depth == 0, 1.0f, weight(i, p.skyPick[i] * skyPdf(sky_, dz, p.side[i])));
    float c[3] = {p.T[0][i] * L.x * w, p.T[1][i] * L.y * w, p.T[2][i] * L.z * w};
    clampIndirect(c, indirect, clamp);
    for (int ch = 0; ch < 3; ++ch) fromSky[ch][i] = selectF(miss, c[ch], 0.0f);
  }
  for (int ch = 0; ch < 3; ++ch)
    for (int i = 0; i < N; ++i) radiance[ch][i] += fromSky[ch][i];
  if (!s_.emissive) return;
  for (int i = 0; i < N; ++i) {
    if (!p.alive[i] || !sp.hit[i]) continue;
    float w = 1;
    const int object = static_cast<int>(sp.id[i]) - 1;  // the ground (id 0) is not light-sampled
    if (depth > 0 && object >= 0 && !f_.emitterOfObject.empty() && f_.emitterOfObject[static_cast<size_t>(object)] >= 0) {
      const Emitter& em = f_.emitters[static_cast<size_t>(f_.emitterOfObject[static_cast<size_t>(object)])];
      const float cosE = std::abs(sp.gx[i] * rays.dx[i] + sp.gy[i] * rays.dy[i] + sp.gz[i] * rays.dz[i]);
      w = weight(i, emitterPdf(em, sp.t[i] * sp.t[i], cosE));
    }
    float c[3] = {p.T[0][i] * sp.er[i] * w, p.T[1][i] * sp.eg[i] * w, p.T[2][i] * sp.eb[i] * w};
    clampIndirect(c, indirect, clamp);
    for (int ch = 0; ch < 3; ++ch) radiance[ch][i] += c[ch];
  }
}

/// One shadow packet towards one light: each live lane's sample from sampleLane(i),
/// weighted T·f·cosθ·Li·w (w: MIS against the BSDF, for n samples of the light), cast,
/// and added where it reaches the light.
template <class SampleLane>
SPINDLE_LANE void PathIntegrator::nextEvent(const SurfacePacket& sp, const Paths& p, bool indirect, float n, SampleLane&& sampleLane,
                           float radiance[3][N]) {
  withLobes(sp.lobes, [&](auto lobes) { nextEventWith<decltype(lobes)::value>(sp, p, indirect, n, sampleLane, radiance); });
}

template <unsigned kLobes, class SampleLane>
SPINDLE_LANE void PathIntegrator::nextEventWith(const SurfacePacket& sp, const Paths& p, bool indirect, float n, SampleLane& sampleLane,
                                                float radiance[3][N]) {
  const bool lightOnly = s_.lightSampling == LightSampling::Light;
  const float clamp = s_.clamp;
  alignas(64) float contrib[3][N];
  RayPacket shadow;
  int cast = 0;  // counted here, in the loop that makes the lanes (a pass of its own costs more)
  for (int i = 0; i < N; ++i) {
    const LightSample l = sampleLane(i);
    const BsdfValue f = evalBsdf<kLobes>(laneOf(sp, i), l.wi);
    const bool some = (f.fcos[0] != 0) | (f.fcos[1] != 0) | (f.fcos[2] != 0);
    // Delta lights (pdf 0) and pure mirrors have no rival strategy.
    const float w = selectF(!(l.pdf > 0) | !(f.pdf > 0) | lightOnly, 1.0f, powerHeuristic(n * l.pdf, f.pdf));
    float c[3];
    for (int ch = 0; ch < 3; ++ch) c[ch] = p.T[ch][i] * f.fcos[ch] * l.Li[ch] * w;
    clampIndirect(c, indirect, clamp);
    const bool finite = finiteF(c[0] + c[1] + c[2]);
    const bool ok = (p.alive[i] != 0) & l.ok & some & finite;
    rayLane(sp, i, ok, l.wi.x, l.wi.y, l.wi.z, l.tfar, shadow);
    cast += ok;
    for (int ch = 0; ch < 3; ++ch) contrib[ch][i] = c[ch];
  }
  if (s_.shadowsThrough) addThrough(s_, f_, false, shadow, cast, contrib, radiance, stats_);
  else addUnblocked(*s_.accel, shadow, cast, contrib, radiance, stats_);
}

void PathIntegrator::lightSamples(const SurfacePacket& sp, int depth, std::uint32_t sample, Paths& p, float radiance[3][N]) {
  const LightSampling mode = s_.lightSampling;
  const bool indirect = depth >= 1;
  std::uint32_t seed[N];  // the lanes' pads for one light, folded (sobol::foldSeed)
  auto seeds = [&](std::uint64_t tag, std::uint64_t light) {
    for (int i = 0; i < N; ++i) seed[i] = sobol::foldSeed(padSeed(p.key[i], tag, depth, light));
  };

  // Area lights: each of them, with its samples at the camera vertex.
  if (mode != LightSampling::Bsdf)  // else found by the BSDF's rays alone
    for (size_t li = 0; li < s_.lights.size(); ++li) {
      const Light& l = s_.lights[li];
      if (l.type != LightType::Area) continue;
      const int n = depth == 0 ? l.samples : 1;
      seeds(kPadLight, li);
      for (int k = 0; k < n; ++k) {
        const std::uint32_t index = sample * static_cast<std::uint32_t>(n) + static_cast<std::uint32_t>(k);
        nextEvent(sp, p, indirect, static_cast<float>(n), [&](int i) SPINDLE_LANE_LAMBDA {
          const sobol::Pad u = sobol::padFolded<2>(index, seed[i]);
          return sampleAreaLight(l, V3{sp.ox[i], sp.oy[i], sp.oz[i]}, u.u[0], u.u[1], n);
        }, radiance);
      }
    }

  // Emitting objects: one of them by its power, a triangle by its area, a point on it.
  if (mode != LightSampling::Bsdf && !f_.emitters.empty()) {
    nextEvent(sp, p, indirect, 1, [&](int i) {
      if (!p.alive[i]) return LightSample{false, {0, 0, 1}, 0, {0, 0, 0}, 0};
      const sobol::Pad u = sobol::pad(sample, padSeed(p.key[i], kPadEmitter, depth));
      return emitterSample(f_.emitters, V3{sp.ox[i], sp.oy[i], sp.oz[i]}, u.u);
    }, radiance);
  }

  LightLanes picks;
  pickedLight(sp, depth, sample, p, picks);
  nextEvent(sp, p, indirect, 1, [&](int i) SPINDLE_LANE_LAMBDA {
    return LightSample{picks.ok[i] != 0, {picks.wx[i], picks.wy[i], picks.wz[i]}, picks.tfar[i],
                       {picks.Li[0][i], picks.Li[1][i], picks.Li[2][i]}, picks.pl[i]};
  }, radiance);
}

/// The point and directional lights and the sky: one of them per vertex, one shadow ray,
/// picked with a chance q proportional to the light it would reflect there unshadowed
/// (a point or directional light: its contribution, f·cosθ·Li, exactly; the sky: the
/// BSDF's albedo, the glossy lobe's taken as 1, times the mean luminance of the sky over
/// the part of the sphere the normal faces), and worth 1/q. What has no chance here
/// gives nothing here; a sky not picked is left to the BSDF's rays, whose MIS weights
/// count the sky's chance (Paths::skyPick).
void PathIntegrator::pickedLight(const SurfacePacket& sp, int depth, std::uint32_t sample, Paths& p, LightLanes& picks) const {
  Pick k;
  skyEstimate(sp, k);
  pick(sp, depth, sample, p, k);
  // Each lane's sample of what it picked: the sky's, then each light's where picked.
  LightLanes out;  // filled here, then copied: writes through `picks` could alias what the loops read
  skySample(k, out);
  pickedLightSamples(sp, k, out);
  // Worth 1/q: the light arriving over q, the density times q.
  for (int i = 0; i < N; ++i) {
    const float q = k.picked[i] / k.total[i], invQ = 1 / q;
    out.ok[i] = out.ok[i] & (k.chosen[i] >= 0) & (q > 0);
    for (int c = 0; c < 3; ++c) out.Li[c][i] = out.Li[c][i] * invQ;
    out.pl[i] = out.pl[i] * q;
  }
  picks = out;
}

/// The sky as each lane sees it: the ground's side, the halves' mean luminance, and the
/// light the lane's surface would reflect from it (the pick's estimate).
void PathIntegrator::skyEstimate(const SurfacePacket& sp, Pick& __restrict k) const {
  // (sideOf and skyHalves, spelt out in the form that vectorises here)
  const bool ground = s_.ground;
  const float groundHeight = s_.groundHeight, upper = sky_.a + 0.5f * sky_.c, lower = sky_.a;
  const float(&rough)[3][N] = roughOf(sp);
  for (int i = 0; i < N; ++i) {
    const bool above = ground & (sp.oz[i] > groundHeight), below = ground & !(sp.oz[i] > groundHeight);
    const float a = selectF(below, 0.0f, upper), b = selectF(above, 0.0f, lower);
    k.side[i] = static_cast<std::int32_t>(above) * kAbove + static_cast<std::int32_t>(below) * kBelow;
    k.up[i] = a, k.low[i] = b;
    // Its light reflected: the albedo of the BSDF's non-delta lobes times the
    // irradiance / π of the halves the normal faces.
    const float albedo = (rough[0][i] + rough[1][i] + rough[2][i]) * (1.0f / 3);
    k.estSky[i] = albedo * (a * (0.5f + 0.5f * sp.nz[i]) + b * (0.5f - 0.5f * sp.nz[i]));
  }
  if (const EnvironmentMap* env = s_.environment)  // the map's mean over the sphere (its samples are not kept to a side)
    for (int i = 0; i < N; ++i) {
      k.side[i] = kBoth;
      k.estSky[i] = (rough[0][i] + rough[1][i] + rough[2][i]) * (1.0f / 3) * env->meanLuminance;
    }
  if (s_.lightSampling == LightSampling::Bsdf)
    for (int i = 0; i < N; ++i) k.estSky[i] = 0;
}

/// A point or directional light's estimate at each lane: the light it reflects,
/// unshadowed (its contribution, but for the path's throughput).
void PathIntegrator::lightEstimate(const SurfacePacket& sp, const Light& l, float* __restrict out) const {
  withLobes(sp.lobes, [&](auto lobes) { lightEstimateWith<decltype(lobes)::value>(sp, l, out); });
}

template <unsigned kLobes>
void PathIntegrator::lightEstimateWith(const SurfacePacket& sp, const Light& l, float* __restrict out) const {
  auto reflected = [&](int i, V3 wi) SPINDLE_LANE_LAMBDA {
    const BsdfValue f = evalBsdf<kLobes>(laneOf(sp, i), wi);
    return (f.fcos[0] * l.power.x + f.fcos[1] * l.power.y + f.fcos[2] * l.power.z) * (1.0f / 3);
  };
  switch (l.type) {  // (no default: a new type is a compile error here)
    case LightType::Point:
      for (int i = 0; i < N; ++i) {
        const PointLightGeometry g = pointLightGeometry(l.position, sp.px[i], sp.py[i], sp.pz[i]);
        out[i] = selectF(g.d2 > 0, reflected(i, {g.wix, g.wiy, g.wiz}) * (g.invD * g.invD), 0.0f);
      }
      return;
    case LightType::Directional: {
      const V3 wi = -1.0f * v3(l.direction);
      for (int i = 0; i < N; ++i) out[i] = reflected(i, wi);
      return;
    }
    case LightType::Area:  // sampled on its own (lightSamples), never picked
      for (int i = 0; i < N; ++i) out[i] = 0;
      return;
  }
}

/// The pick of each lane: the candidates in one order, the sky (index 0), then the point
/// and directional lights (1 + their index), each with the chance of its estimate.
void PathIntegrator::pick(const SurfacePacket& sp, int depth, std::uint32_t sample, Paths& __restrict p, Pick& __restrict k) const {
  const std::vector<Light>& lights = s_.lights;
  auto delta = [&](const Light& l) { return isDeltaLight(l.type); };
  // The estimates of the first kKept lights are kept for the pick; later ones are
  // computed again there.
  constexpr size_t kKept = 4;
  alignas(64) float kept[kKept][N], est[N];
  for (int i = 0; i < N; ++i) k.total[i] = k.estSky[i];
  for (size_t l = 0, j = 0; l < lights.size(); ++l)
    if (delta(lights[l])) {
      float* out = j < kKept ? kept[j] : est;
      lightEstimate(sp, lights[l], out);
      for (int i = 0; i < N; ++i) k.total[i] += out[i];
      ++j;
    }
  for (int i = 0; i < N; ++i) p.skyPick[i] = selectF(k.total[i] > 0, k.estSky[i] / k.total[i], 0.0f);
  // One pad per vertex: the pick (dimension 2) and the sky's direction (0 and 1).
  std::uint32_t seed[N];
  for (int i = 0; i < N; ++i) seed[i] = sobol::foldSeed(padSeed(p.key[i], kPadSky, depth));
  for (int i = 0; i < N; ++i) {
    const sobol::Pad pad = sobol::padFolded<3>(sample, seed[i]);
    k.u[0][i] = pad.u[0], k.u[1][i] = pad.u[1], k.u[2][i] = pad.u[2] * k.total[i];
  }
  // The pick: the first candidate whose running sum passes u·total (the last one with an
  // estimate if rounding carries u·total to the total itself). -1: none.
  // (Candidates' indices as floats: selects of one type vectorise.)
  alignas(64) float acc[N], last[N], chosenF[N], lastF[N];
  auto consider = [&](float index, const float e[N]) {
    for (int i = 0; i < N; ++i) {
      acc[i] += e[i];
      const bool some = e[i] > 0, take = (chosenF[i] < 0) & some & (k.u[2][i] < acc[i]);
      chosenF[i] = selectF(take, index, chosenF[i]), k.picked[i] = selectF(take, e[i], k.picked[i]);
      lastF[i] = selectF(some, index, lastF[i]), last[i] = selectF(some, e[i], last[i]);
    }
  };
  for (int i = 0; i < N; ++i) acc[i] = 0, k.picked[i] = 0, last[i] = 0, chosenF[i] = -1, lastF[i] = -1;
  consider(0, k.estSky);
  for (size_t l = 0, j = 0; l < lights.size(); ++l)
    if (delta(lights[l])) {
      if (j >= kKept) lightEstimate(sp, lights[l], est);
      consider(static_cast<float>(l + 1), j < kKept ? kept[j] : est);
      ++j;
    }
  for (int i = 0; i < N; ++i) {
    const bool none = chosenF[i] < 0;
    k.chosen[i] = static_cast<std::int32_t>(selectF(none, lastF[i], chosenF[i]));
    k.picked[i] = selectF(none, last[i], k.picked[i]);
  }
}

/// A sky direction for every lane, by its luminance over the halves the lane sees.
void PathIntegrator::skySample(const Pick& k, LightLanes& __restrict out) const {
  const SkyLuminance L = sky_;
  const Background sky = s_.background;
  const EnvironmentMap* env = s_.environment;
  auto store = [&](int i, const LightSample& l) SPINDLE_LANE_LAMBDA {
    out.ok[i] = l.ok;
    out.wx[i] = l.wi.x, out.wy[i] = l.wi.y, out.wz[i] = l.wi.z, out.tfar[i] = l.tfar;
    out.Li[0][i] = l.Li[0], out.Li[1][i] = l.Li[1], out.Li[2][i] = l.Li[2], out.pl[i] = l.pdf;
  };
  // (One loop per kind of sky: a choice per lane between the two kept both scalar.)
  if (env && env->sampled) {
    // The pixels and what they hold first (gathers), then the arithmetic in a vector loop.
    alignas(64) std::int32_t at[N];
    alignas(64) float density[N], r[N], g[N], b[N];
    for (int i = 0; i < N; ++i) {
      at[i] = environmentPixel(*env, k.u[0][i]);
      const float* c = &env->rgb[3 * static_cast<size_t>(at[i])];
      density[i] = env->density[static_cast<size_t>(at[i])], r[i] = c[0], g[i] = c[1], b[i] = c[2];
    }
    for (int i = 0; i < N; ++i) store(i, environmentSampleIn(*env, at[i], density[i], r[i], g[i], b[i], k.u[1][i]));
  } else if (env)
    for (int i = 0; i < N; ++i) store(i, environmentSample(*env, k.u[0][i], k.u[1][i]));
  else
    for (int i = 0; i < N; ++i) store(i, spindle::SPINDLE_KERNEL_NS::skySample(sky, L, k.up[i], k.low[i], k.side[i], k.u[0][i], k.u[1][i]));
}

/// Where a lane picked a point or directional light: that light's sample in place of the sky's.
void PathIntegrator::pickedLightSamples(const SurfacePacket& sp, const Pick& k, LightLanes& __restrict out) const {
  float(&wx)[N] = out.wx, (&wy)[N] = out.wy, (&wz)[N] = out.wz, (&tfar)[N] = out.tfar, (&pl)[N] = out.pl;
  float(&Li)[3][N] = out.Li;
  std::int32_t(&ok)[N] = out.ok;
  // Lane i becomes light sample l where it is `mine` (a macro: a function or lambda
  // taking the lanes kept these loops scalar).
#define SPINDLE_TAKE_SAMPLE(mine, l)                                                                                 \
  ok[i] = (mine) ? static_cast<std::int32_t>((l).ok) : ok[i];                                                        \
  wx[i] = selectF(mine, (l).wi.x, wx[i]), wy[i] = selectF(mine, (l).wi.y, wy[i]), wz[i] = selectF(mine, (l).wi.z, wz[i]); \
  tfar[i] = selectF(mine, (l).tfar, tfar[i]), pl[i] = selectF(mine, (l).pdf, pl[i]);                                  \
  for (int c = 0; c < 3; ++c) Li[c][i] = selectF(mine, (l).Li[c], Li[c][i])
  for (size_t l = 0; l < s_.lights.size(); ++l) {
    const Light& light = s_.lights[l];
    const std::int32_t index = static_cast<std::int32_t>(l + 1);
    // (A loop each: one that chose between the kinds per lane would not vectorise.)
    switch (light.type) {  // (no default: a new type is a compile error here)
      case LightType::Point:
        for (int i = 0; i < N; ++i) {
          const bool mine = k.chosen[i] == index;
          const LightSample sample = samplePointLight(light, sp.px[i], sp.py[i], sp.pz[i]);
          SPINDLE_TAKE_SAMPLE(mine, sample);
        }
        break;
      case LightType::Directional: {
        const LightSample sample = sampleDirectionalLight(light);
        for (int i = 0; i < N; ++i) {
          const bool mine = k.chosen[i] == index;
          SPINDLE_TAKE_SAMPLE(mine, sample);
        }
        break;
      }
      case LightType::Area:  // sampled on its own (lightSamples), never picked
        break;
    }
  }
#undef SPINDLE_TAKE_SAMPLE
}

bool PathIntegrator::scatter(const SurfacePacket& sp, int depth, std::uint32_t sample, Paths& __restrict p, RayPacket& __restrict next) const {
  return withLobes(sp.lobes, [&](auto lobes) { return scatterWith<decltype(lobes)::value>(sp, depth, sample, p, next); });
}

template <unsigned kLobes>
bool PathIntegrator::scatterWith(const SurfacePacket& sp, int depth, std::uint32_t sample, Paths& __restrict p,
                                 RayPacket& __restrict next) const {
  std::uint32_t seed[N];
  for (int i = 0; i < N; ++i) seed[i] = sobol::foldSeed(padSeed(p.key[i], kPadBsdf, depth));
  // Russian roulette before a path's third vertex and on: it goes on with the chance of
  // its throughput's largest channel (when under 1), and is worth that much more. The
  // throughput as energy (etaScale: a ray inside glass carries radiance 1/η² of the
  // energy it carries), so that entering a solid does not kill the paths that leave it.
  const bool roulette = depth >= 1;
  // A packet of diffuse surfaces (and cut-outs' ways through) alone samples without the
  // other lobes' arithmetic (sampleDiffuseBsdf: the same bits where it covers every lane).
  // A packet whose lobes, but for the diffuse one, are all delta lobes (glass and mirrors
  // on a diffuse floor) samples without drawing a microfacet normal.
  std::int32_t diffuse = 1, smooth = 1;
  for (int i = 0; i < N; ++i) {
    const SurfaceLane s = laneOf(sp, i);
    diffuse &= static_cast<std::int32_t>(diffuseSamplingCovers(s)), smooth &= static_cast<std::int32_t>(smoothSamplingCovers(s));
  }
  if (kLobes == kLobeDiffuse && diffuse) return scatterLanes<kLobes, kSampleDiffuse>(sp, seed, roulette, sample, p, next);
  if (smooth) return scatterLanes<kLobes, kSampleSmooth>(sp, seed, roulette, sample, p, next);
  return scatterLanes<kLobes, kSampleAny>(sp, seed, roulette, sample, p, next);
}

template <unsigned kLobes, int kSampling>
bool PathIntegrator::scatterLanes(const SurfacePacket& sp, const std::uint32_t seed[N], bool roulette, std::uint32_t sample,
                                  Paths& __restrict p, RayPacket& __restrict next) const {
  std::int32_t any = 0;
  for (int i = 0; i < N; ++i) {
    const sobol::Pad u = sobol::padFolded(sample, seed[i]);
    const Basis frame{{p.tx[i], p.ty[i], p.tz[i]}, {p.bx[i], p.by[i], p.bz[i]}};
    const BsdfSample b = kSampling == kSampleDiffuse ? sampleDiffuseBsdf(laneOf(sp, i), frame, u.u[0], u.u[1], u.u[2])
                                                     : sampleBsdf<kLobes, kSampling == kSampleSmooth>(laneOf(sp, i), frame, u.u[0], u.u[1], u.u[2]);
    const V3 wi = b.wi;
    const float(&w)[3] = b.weight;
    float T[3];
    for (int c = 0; c < 3; ++c) T[c] = p.T[c][i] * w[c];
    const float etaScale = p.etaScale[i] * b.etaScale;
    const float m = std::max(T[0], std::max(T[1], T[2])) * etaScale;
    const bool rr = roulette & (m < 1);
    const bool goesOn = (p.alive[i] != 0) & b.ok & (!rr | (u.u[3] < m));
    for (int c = 0; c < 3; ++c) p.T[c][i] = selectF(rr, T[c] / m, T[c]);
    p.alive[i] = goesOn;
    p.pdf[i] = b.pdf, p.delta[i] = b.delta, p.etaScale[i] = etaScale;
    p.camera[i] = p.camera[i] & static_cast<std::int32_t>(b.through);
    p.side[i] = sideOf(s_, sp, i);
    rayLane(sp, i, goesOn, wi.x, wi.y, wi.z, kInf, next);
    any |= goesOn;
  }
  return any != 0;
}

std::unique_ptr<Integrator> makePathIntegrator(const TracerScene& s, const FrameData& f, FrameStats& stats) {
  return std::make_unique<PathIntegrator>(s, f, stats);
}

}  // namespace spindle::SPINDLE_KERNEL_NS
