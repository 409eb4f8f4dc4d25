// render.integrator: direct (integrator.h). Per surface the camera or a mirror sees: the
// sky where it sees none, emission, ambient light, one shadow ray per light sample (each
// point and directional light once, each area light `samples` times), then the mirror
// bounce, as one packet, to render.max_depth. The lights and the BSDF are lights.h's and
// bsdf.h's, as the path integrator's are; the mirror takes its share r of the BSDF.
#include <cmath>

#include "trace/bsdf.h"
#include "trace/integrator.h"
#include "trace/lights.h"
#include "trace/sampling.h"
#include "trace/surface_packet.h"

// Compiled once per instruction set (CMakeLists.txt); each build in its own namespace.
namespace spindle::SPINDLE_KERNEL_NS {

namespace {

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
  /// Light that reaches the surfaces directly: ambient, then every light's samples.
  void directLight(const SurfacePacket& sp, int depth, const std::uint64_t key[N], float local[3][N]);
  /// One shadow packet: each lane's light sample from sampleLane(i), its contribution
  /// f·cosθ·Li, cast, and added to `sum` where it reaches the light.
  template <bool kGlossy, class SampleLane>
  void lightPacket(const SurfacePacket& sp, SampleLane&& sampleLane, float sum[3][N]);
  /// The mirror bounce of the lanes on reflective surfaces, as one packet.
  void mirrorBounce(const SurfacePacket& sp, const float weight[3][N], int depth, const std::uint64_t key[N],
                    float radiance[3][N]);

  const TracerScene& s_;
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

void DirectIntegrator::traceSample(RayHitPacket& camera, std::uint32_t sample, const PixelBlock& pixels,
                                   float radiance[3][N], FilmBlock& film) {
  // Keys for the sample's random numbers; only sampled (area) lights draw any.
  if (!s_.randomLights) return trace(camera, kUnitWeight, 0, kNoKeys, radiance, &film);
  alignas(64) std::uint64_t key[N];
  for (int i = 0; i < N; ++i) key[i] = hashCoords(pixels.key[i], static_cast<std::uint64_t>(sample));
  trace(camera, kUnitWeight, 0, key, radiance, &film);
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

  alignas(64) float local[3][N];
  directLight(sp, depth, key, local);
  for (int i = 0; i < N; ++i) {
    radiance[0][i] += weight[0][i] * local[0][i];
    radiance[1][i] += weight[1][i] * local[1][i];
    radiance[2][i] += weight[2][i] * local[2][i];
  }
  mirrorBounce(sp, weight, depth, key, radiance);
}

void DirectIntegrator::directLight(const SurfacePacket& sp, int depth, const std::uint64_t key[N], float local[3][N]) {
  // Ambient light: from everywhere, unshadowed, returned by the BSDF's albedo.
  const float amb[3] = {s_.ambient.x, s_.ambient.y, s_.ambient.z};
  for (int i = 0; i < N; ++i) {
    const bool hit = sp.hit[i] != 0;
    const float albedo[3] = {sp.ar[i], sp.ag[i], sp.ab[i]};
    for (int c = 0; c < 3; ++c) local[c][i] = selectF(hit, amb[c] * uniformAlbedo(albedo[c], sp.spec[i], sp.refl[i]), 0.0f);
  }
  // (Without a glossy lane in the packet the glossy lobe is 0 everywhere: left out.)
  const bool glossy = sp.anySpecular;
  for (size_t li = 0; li < s_.lights.size(); ++li) {
    const Light& light = s_.lights[li];
    switch (light.type) {  // (no default: a new type is a compile error here)
      case LightType::Point: {
        auto point = [&](int i) SPINDLE_LANE_LAMBDA { return samplePointLight(light, sp.px[i], sp.py[i], sp.pz[i]); };
        if (glossy) lightPacket<true>(sp, point, local);
        else lightPacket<false>(sp, point, local);
        break;
      }
      case LightType::Directional: {
        const LightSample sample = sampleDirectionalLight(light);
        auto directional = [&](int) SPINDLE_LANE_LAMBDA { return sample; };
        if (glossy) lightPacket<true>(sp, directional, local);
        else lightPacket<false>(sp, directional, local);
        break;
      }
      case LightType::Area:
        for (int k = 0; k < light.samples; ++k) {
        auto area = [&](int i) {
          const std::uint64_t h = hashCoords(key[i], static_cast<std::uint64_t>(depth), static_cast<std::uint64_t>(li),
                                             static_cast<std::uint64_t>(k));
          return sampleAreaLight(light, V3{sp.ox[i], sp.oy[i], sp.oz[i]}, hashToFloat(h), hashToFloat(mix64(h)), light.samples);
        };
        if (glossy) lightPacket<true>(sp, area, local);
        else lightPacket<false>(sp, area, local);
      }
        break;
    }
  }
}

template <bool kGlossy, class SampleLane>
void DirectIntegrator::lightPacket(const SurfacePacket& sp, SampleLane&& sampleLane, float sum[3][N]) {
  alignas(64) float contrib[3][N];
  RayPacket shadow;
  int cast = 0;  // counted here, in the loop that makes the lanes (a pass of its own costs more)
  for (int i = 0; i < N; ++i) {
    const LightSample l = sampleLane(i);
    const BsdfValue f = evalBsdf<kGlossy>(laneOf(sp, i), l.wi);
    const bool some = (f.fcos[0] != 0) | (f.fcos[1] != 0) | (f.fcos[2] != 0);
    float c[3];
    for (int ch = 0; ch < 3; ++ch) c[ch] = f.fcos[ch] * l.Li[ch];
    const bool finite = finiteF(c[0] + c[1] + c[2]);
    const bool ok = (sp.hit[i] != 0) & l.ok & (l.tfar > 0) & some & finite;
    rayLane(sp, i, ok, l.wi.x, l.wi.y, l.wi.z, l.tfar, shadow);
    cast += ok;
    for (int ch = 0; ch < 3; ++ch) contrib[ch][i] = c[ch];
  }
  addUnblocked(*s_.accel, shadow, cast, contrib, sum, stats_);
}

void DirectIntegrator::mirrorBounce(const SurfacePacket& sp, const float weight[3][N], int depth, const std::uint64_t key[N],
                                    float radiance[3][N]) {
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
    const V3 r = mirrorDirection(laneOf(sp, i));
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
