// render.integrator: direct (integrator.h). Per surface the camera or a chain of delta
// lobes sees: the sky where it sees none, emission, ambient light, one shadow ray per
// light sample (each point and directional light once, each area light `samples` times)
// through the rough lobes, then the delta lobes' chains (Whitted style): the mirror
// bounce of the smooth reflections and the smooth transmission's refracted (or, on a
// sheet, straight-through) ray, each as one packet, to render.max_depth. The lights and
// the BSDF are lights.h's and bsdf.h's, as the path integrator's are.
#include <cmath>

#include "trace/bsdf.h"
#include "trace/environment.h"
#include "trace/integrator.h"
#include "trace/lights.h"
#include "trace/sampling.h"
#include "trace/surface_packet.h"

// Compiled once per instruction set (CMakeLists.txt); each build in its own namespace.
namespace spindle::SPINDLE_KERNEL_NS {

namespace {

class DirectIntegrator final : public Integrator {
 public:
  DirectIntegrator(const TracerScene& s, const FrameData& f, FrameStats& st) : s_(s), f_(f), stats_(st), decoder_(s, f) {}

  void traceSample(RayHitPacket& camera, std::uint32_t sample, const PixelBlock& pixels, float radiance[3][N],
                   FilmBlock& film) override;

 private:
  /// The light `packet` brings back, times `weight`, into radiance; its camera hits to
  /// `film` (depth 0).
  /// `cameraSees`: the camera's own ray, or its way on through cut-outs (on a transparent
  /// film the sky it meets is the compositor's background).
  /// (radiance is __restrict: no caller's weights are its lanes, and the lane loops that
  /// add to it vectorise without a check for overlap.)
  void trace(RayHitPacket& packet, const float weight[3][N], int depth, const std::uint64_t key[N], float (*__restrict radiance)[N],
             FilmBlock* film, bool cameraSees);
  /// Light that reaches the surfaces directly: ambient, then every light's samples.
  [[gnu::always_inline]] inline void directLight(const SurfacePacket& sp, int depth, const std::uint64_t key[N], float local[3][N]);
  /// One shadow packet: each lane's light sample from sampleLane(i), its contribution
  /// f·cosθ·Li, cast, and added to `sum` where it reaches the light.
  /// (sp is __restrict, and sampleLane reads the packet it is handed: through the
  /// lambda's own reference GCC could not tell the packet from the shadow rays, and
  /// checked the two for overlap on every call.)
  template <unsigned kLobes, class SampleLane>
  void lightPacket(const SurfacePacket& __restrict sp, SampleLane&& sampleLane, float sum[3][N]);
  template <class SampleLane>
  void lightPackets(const SurfacePacket& sp, SampleLane&& sampleLane, float sum[3][N]);
  /// The environment map's light (environment.samples pairs of a map sample and a BSDF
  /// sample, by multiple importance sampling).
  template <unsigned kLobes>
  void environmentLight(const SurfacePacket& sp, int depth, const std::uint64_t key[N], float sum[3][N]);
  /// The delta lobes' chains: the mirror bounce and the refracted rays, a packet each.
  /// (Not inlined: its three packets made trace's stack frame twice its size for every
  /// packet, chains or none, and the hot lines of the stages' frames met in the cache.)
  [[gnu::noinline]] void smoothChains(const SurfacePacket& sp, const float weight[3][N], int depth, const std::uint64_t key[N],
                    float radiance[3][N], bool cameraSees);

  const TracerScene& s_;
  const FrameData& f_;
  FrameStats& stats_;
  SurfaceDecoder decoder_;
};

// The camera rays' weight, and the keys where no light draws random numbers: constants,
// so that no sample spends a pass over 16 lanes setting them.
static_assert(N == 16, "kUnitWeight lists 16 lanes");
alignas(64) constexpr float kUnitWeight[3][N] = {{1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1},
                                                 {1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1},
                                                 {1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1}};
alignas(64) constexpr std::uint64_t kNoKeys[N] = {};

/// The weight below which a chain of delta lobes is not followed (smoothChains).
constexpr float kChainCutoff = 1e-4f;

SPINDLE_HOT void DirectIntegrator::traceSample(RayHitPacket& camera, std::uint32_t sample, const PixelBlock& pixels,
                                   float radiance[3][N], FilmBlock& film) {
  // Keys for the sample's random numbers; only sampled (area) lights draw any.
  if (!s_.randomLights) return trace(camera, kUnitWeight, 0, kNoKeys, radiance, &film, true);
  alignas(64) std::uint64_t key[N];
  for (int i = 0; i < N; ++i) key[i] = hashCoords(pixels.key[i], static_cast<std::uint64_t>(sample));
  trace(camera, kUnitWeight, 0, key, radiance, &film, true);
}

SPINDLE_HOT void DirectIntegrator::trace(RayHitPacket& packet, const float weight[3][N], int depth, const std::uint64_t key[N],
                             float (*__restrict radiance)[N], FilmBlock* film, bool cameraSees) {
  const RayPacket& rays = packet.ray;
  const HitPacket& hits = packet.hit;
  s_.accel->intersect(packet, depth == 0);
  (depth == 0 ? stats_.cameraRays : stats_.secondaryRays) += static_cast<std::uint64_t>(activeLanes(rays));

  SurfacePacket sp;
  decoder_.decode(rays, hits, sp);
  // What reaches a surface from inside an absorbing solid is worth less by what the way
  // there absorbed (the sky's rays met no surface: no absorption).
  alignas(64) float absorbed[3][N];
  const float(*w)[N] = weight;
  if (sp.anyAbsorb) {
    for (int c = 0; c < 3; ++c)
      for (int i = 0; i < N; ++i) absorbed[c][i] = weight[c][i] * sp.absorb[c][i];
    w = absorbed;
  }

  // Sky for the rays that hit nothing (not for camera rays on a transparent film: there
  // the sky is what a compositor puts behind the frame).
  const bool skyVisible = !cameraSees || !s_.transparentFilm;
  if (sp.anyMiss && s_.environment)
    for (int i = 0; i < N; ++i) {
      if (!(skyVisible & (rays.valid[i] != 0) & (sp.hit[i] == 0))) continue;
      const glm::vec3 L = environmentHit(*s_.environment, rays.dx[i], rays.dy[i], rays.dz[i], true).L;
      radiance[0][i] += weight[0][i] * L.x, radiance[1][i] += weight[1][i] * L.y, radiance[2][i] += weight[2][i] * L.z;
    }
  else if (sp.anyMiss)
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
      radiance[0][i] += hit ? w[0][i] * sp.er[i] : 0.0f;
      radiance[1][i] += hit ? w[1][i] * sp.eg[i] : 0.0f;
      radiance[2][i] += hit ? w[2][i] * sp.eb[i] : 0.0f;
    }
  // A packet of sky alone is done: no coverage, no light, no chain (and its closures were
  // never set up: SurfaceDecoder::materialLanes).
  if (!sp.anyHit) return;
  if (film) film->addCameraHits(hits, sp);

  alignas(64) float local[3][N];
  directLight(sp, depth, key, local);
  for (int i = 0; i < N; ++i) {
    radiance[0][i] += w[0][i] * local[0][i];
    radiance[1][i] += w[1][i] * local[1][i];
    radiance[2][i] += w[2][i] * local[2][i];
  }
  if (sp.anyDelta && depth < s_.maxDepth) smoothChains(sp, w, depth, key, radiance, cameraSees);  // (its frame costs a call)
}

void DirectIntegrator::directLight(const SurfacePacket& sp, int depth, const std::uint64_t key[N], float local[3][N]) {
  // Ambient light: from everywhere, unshadowed, returned by the rough lobes' albedo (the
  // delta lobes' chains meet it where they end).
  const float amb[3] = {s_.ambient.x, s_.ambient.y, s_.ambient.z};
  auto ambient = [&](const float(&rough)[3][N]) SPINDLE_LANE_LAMBDA {
    for (int i = 0; i < N; ++i) {
      const bool hit = sp.hit[i] != 0;
      for (int c = 0; c < 3; ++c) local[c][i] = selectF(hit, amb[c] * rough[c][i], 0.0f);
    }
  };
  if (sp.lambert) ambient(sp.kd);  // (roughOf's choice outside the loop)
  else ambient(sp.rough);
  for (size_t li = 0; li < s_.lights.size(); ++li) {
    const Light& light = s_.lights[li];
    switch (light.type) {  // (no default: a new type is a compile error here)
      case LightType::Point: {
        auto point = [&](const SurfacePacket& at, int i) SPINDLE_LANE_LAMBDA { return samplePointLight(light, at.px[i], at.py[i], at.pz[i]); };
        lightPackets(sp, point, local);
        break;
      }
      case LightType::Directional: {
        const LightSample sample = sampleDirectionalLight(light);
        auto directional = [&](const SurfacePacket&, int) SPINDLE_LANE_LAMBDA { return sample; };
        lightPackets(sp, directional, local);
        break;
      }
      case LightType::Area:
        for (int k = 0; k < light.samples; ++k) {
        auto area = [&](const SurfacePacket& at, int i) {
          const std::uint64_t h = hashCoords(key[i], static_cast<std::uint64_t>(depth), static_cast<std::uint64_t>(li),
                                             static_cast<std::uint64_t>(k));
          return sampleAreaLight(light, V3{at.ox[i], at.oy[i], at.oz[i]}, hashToFloat(h), hashToFloat(mix64(h)), light.samples);
        };
        lightPackets(sp, area, local);
      }
        break;
    }
  }
  // The environment map: `environment.samples` times, a direction by its luminance and
  // one by the BSDF, each a shadow ray, weighted against each other by the power
  // heuristic (a glossy lobe's highlight of a bright sky is the BSDF's to find).
  if (s_.environment)
    withLobes(sp.lobes, [&](auto lobes) { environmentLight<decltype(lobes)::value>(sp, depth, key, local); });
}

template <unsigned kLobes>
void DirectIntegrator::environmentLight(const SurfacePacket& sp, int depth, const std::uint64_t key[N], float sum[3][N]) {
  const EnvironmentMap& env = *s_.environment;
  const float share = 1.0f / static_cast<float>(s_.environmentSamples);
  for (int k = 0; k < s_.environmentSamples; ++k) {
    alignas(64) float contrib[3][N];
    RayPacket shadow;
    int cast = 0;
    for (int pass = 0; pass < 2; ++pass) {  // the map's sample, then the BSDF's
      cast = 0;
      for (int i = 0; i < N; ++i) {
        const std::uint64_t h = hashCoords(key[i], static_cast<std::uint64_t>(depth), 0x656e76 + static_cast<std::uint64_t>(pass),
                                           static_cast<std::uint64_t>(k));
        const float u0 = hashToFloat(h), u1 = hashToFloat(mix64(h)), u2 = hashToFloat(mix64(h + 1));
        const SurfaceLane s = laneOf(sp, i);
        V3 wi;
        float c[3], w;
        bool ok;
        if (pass == 0) {
          const LightSample l = environmentSample(env, u0, u1);
          const BsdfValue f = evalBsdf<kLobes>(s, l.wi);
          wi = l.wi, ok = l.ok;
          w = powerHeuristic(l.pdf, f.pdf);
          for (int ch = 0; ch < 3; ++ch) c[ch] = f.fcos[ch] * l.Li[ch];
        } else {
          const BsdfSample b = sampleBsdf<kLobes>(s, basisAround(s.n), u0, u1, u2);
          wi = b.wi, ok = b.ok & !b.delta;  // (the delta lobes' light is their chains')
          const EnvironmentHit e = environmentHit(env, wi.x, wi.y, wi.z, false);
          const glm::vec3 L = e.L;
          w = powerHeuristic(b.pdf, e.pdf);
          c[0] = b.weight[0] * L.x, c[1] = b.weight[1] * L.y, c[2] = b.weight[2] * L.z;
        }
        for (int ch = 0; ch < 3; ++ch) c[ch] *= w * share;
        const bool some = (c[0] != 0) | (c[1] != 0) | (c[2] != 0);
        const bool finite = finiteF(c[0] + c[1] + c[2]);
        const bool go = (sp.hit[i] != 0) & ok & some & finite;
        rayLane(sp, i, go, wi.x, wi.y, wi.z, 1e30f, shadow);
        cast += go;
        for (int ch = 0; ch < 3; ++ch) contrib[ch][i] = c[ch];
      }
      if (s_.shadowsThrough) addThrough(s_, f_, true, shadow, cast, contrib, sum, stats_);
      else addUnblocked(*s_.accel, shadow, cast, contrib, sum, stats_);
    }
  }
}

/// lightPacket with the lobes the packet has (a lane loop per set: each vectorises alone).
template <class SampleLane>
void DirectIntegrator::lightPackets(const SurfacePacket& sp, SampleLane&& sampleLane, float sum[3][N]) {
  if (sp.lobes == kLobeDiffuse) lightPacket<kLobeDiffuse>(sp, sampleLane, sum);
  else if ((sp.lobes & ~unsigned{kClassicLobes}) == 0) lightPacket<kClassicLobes>(sp, sampleLane, sum);
  else lightPacket<kAllLobes>(sp, sampleLane, sum);
}

template <unsigned kLobes, class SampleLane>
SPINDLE_HOT void DirectIntegrator::lightPacket(const SurfacePacket& __restrict sp, SampleLane&& sampleLane, float sum[3][N]) {
  alignas(64) float contrib[3][N];
  RayPacket shadow;
  int cast = 0;  // counted here, in the loop that makes the lanes (a pass of its own costs more)
  for (int i = 0; i < N; ++i) {
    const LightSample l = sampleLane(sp, i);
    const BsdfValue f = evalBsdf<kLobes>(lightLane<kLobes>(sp, i), l.wi);  // (fcos only: a lean packet's lanes)
    const bool some = (f.fcos[0] != 0) | (f.fcos[1] != 0) | (f.fcos[2] != 0);
    float c[3];
    for (int ch = 0; ch < 3; ++ch) c[ch] = f.fcos[ch] * l.Li[ch];
    const bool finite = finiteF(c[0] + c[1] + c[2]);
    const bool ok = (sp.hit[i] != 0) & l.ok & (l.tfar > 0) & some & finite;
    // (Lobes that only reflect light nothing below the geometric surface: no lane's ray
    // leaves beyond it.)
    rayLane<(kLobes & kLobeTransmission) != 0>(sp, i, ok, l.wi.x, l.wi.y, l.wi.z, l.tfar, shadow);
    cast += ok;
    for (int ch = 0; ch < 3; ++ch) contrib[ch][i] = c[ch];
  }
  if (s_.shadowsThrough) addThrough(s_, f_, true, shadow, cast, contrib, sum, stats_);
  else addUnblocked(*s_.accel, shadow, cast, contrib, sum, stats_);
}

void DirectIntegrator::smoothChains(const SurfacePacket& sp, const float weight[3][N], int depth, const std::uint64_t key[N],
                                    float radiance[3][N], bool cameraSees) {
  if (!sp.anyDelta || depth >= s_.maxDepth) return;
  RayHitPacket mirrorPacket, refractPacket, passPacket;
  alignas(64) float mirrorWeight[3][N], refractWeight[3][N], passWeight[3][N];
  bool anyMirror = false, anyRefract = false, anyPass = false;
  for (int i = 0; i < N; ++i) {
    mirrorPacket.ray.setInactive(i), refractPacket.ray.setInactive(i), passPacket.ray.setInactive(i);
    // Inactive lanes carry weight 0: the next bounce multiplies every lane's weight (by a
    // zero where there is no surface), and stack garbage could be a NaN.
    for (int c = 0; c < 3; ++c) mirrorWeight[c][i] = refractWeight[c][i] = passWeight[c][i] = 0;
    if (!sp.hit[i]) continue;
    // A lane with no delta lobe (its smooth lobes weigh nothing, nothing goes through)
    // starts no chain: skipped before smoothWeights' arithmetic, whose weights would be 0.
    const bool smoothS = sp.alpha[i] < kSmoothAlpha, smoothC = sp.alphaC[i] < kSmoothAlpha;
    bool delta = (smoothC & (sp.kc[i] > 0)) | (sp.pass[i] > 0);
    for (int c = 0; c < 3; ++c) delta |= (smoothS & ((sp.ks[c][i] > 0) | (sp.km[c][i] > 0))) | (sp.kt[c][i] > 0);
    if (!delta) continue;
    const SurfaceLane s = laneOf(sp, i);
    const SmoothWeights sw = smoothWeights(s);
    const V3 r = mirrorDirection(s), t = sw.refracted;
    const bool mirrorOk = sw.anyMirror && r.x * sp.gx[i] + r.y * sp.gy[i] + r.z * sp.gz[i] > 0 && finite3(r.x, r.y, r.z);
    const bool refractOk = sw.anyRefract && t.x * sp.gx[i] + t.y * sp.gy[i] + t.z * sp.gz[i] < 0 && finite3(t.x, t.y, t.z);
    // A chain worth less than kChainCutoff of the camera ray's light is not followed: a
    // glass object's reflections and refractions branch at every surface, and the tree
    // would otherwise grow as 2^max_depth.
    float mw[3], rw[3];
    for (int c = 0; c < 3; ++c) mw[c] = weight[c][i] * sw.mirror[c], rw[c] = weight[c][i] * sw.refract[c];
    if (mirrorOk && maxOf(mw) > kChainCutoff) {
      bounceLane(sp, i, r.x, r.y, r.z, mirrorPacket.ray);
      for (int c = 0; c < 3; ++c) mirrorWeight[c][i] = mw[c];
      anyMirror = true;
    }
    if (refractOk && maxOf(rw) > kChainCutoff) {
      bounceLane(sp, i, t.x, t.y, t.z, refractPacket.ray);
      for (int c = 0; c < 3; ++c) refractWeight[c][i] = rw[c];
      anyRefract = true;
    }
    // A cut-out's way straight through.
    float pw[3];
    for (int c = 0; c < 3; ++c) pw[c] = weight[c][i] * sw.pass;
    if (maxOf(pw) > kChainCutoff) {
      bounceLane(sp, i, -sp.wx[i], -sp.wy[i], -sp.wz[i], passPacket.ray);
      for (int c = 0; c < 3; ++c) passWeight[c][i] = pw[c];
      anyPass = true;
    }
  }
  if (anyMirror) trace(mirrorPacket, mirrorWeight, depth + 1, key, radiance, nullptr, false);
  if (anyRefract) trace(refractPacket, refractWeight, depth + 1, key, radiance, nullptr, false);
  if (anyPass) trace(passPacket, passWeight, depth + 1, key, radiance, nullptr, cameraSees);
}

}  // namespace

std::unique_ptr<Integrator> makeDirectIntegrator(const TracerScene& s, const FrameData& f, FrameStats& stats) {
  return std::make_unique<DirectIntegrator>(s, f, stats);
}

}  // namespace spindle::SPINDLE_KERNEL_NS
