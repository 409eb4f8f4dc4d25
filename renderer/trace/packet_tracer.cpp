#include "trace/packet_tracer.h"

#include <cmath>
#include <limits>
#include <type_traits>

#include "trace/path_tracer.h"
#include "trace/sampling.h"
#include "trace/surface_packet.h"

// Compiled once per instruction set (CMakeLists.txt); each build in its own namespace.
namespace spindle::SPINDLE_KERNEL_NS {

namespace {

// The kernels call no glm function that is not a plain accessor (tests/kernel_symbols.sh).

class BlockTracer {
 public:
  BlockTracer(const TracerScene& s, const FrameData& f, FrameStats& st) : s_(s), stats_(st), decoder_(s, f) {}

  void trace(RayHitPacket& packet, const float weight[3][N], int depth, const std::uint64_t key[N], float radiance[3][N],
             PixelSums* first);

 private:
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
  if (first) decoder_.accumulateFirst(hits, sp, *first);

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

void traceBlock(const TracerScene& s, const FrameData& f, int bx, int by, Framebuffer& fb, FrameStats& stats) {
  const int W = s.width, H = s.height, S = s.samples;
  BlockTracer tracer(s, f, stats);
  PathTracer pathTracer(s, f, stats);  // render.integrator: path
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
  // render.noise_threshold: a pixel stops taking samples once its error estimate is
  // under the threshold (Cycles' estimate: the mean of all samples against twice the
  // mean of the odd ones), checked every 4 samples from min_samples on.
  const bool adaptive = s.noiseThreshold > 0;
  int taken[N];
  bool converged[N];
  alignas(64) float oddR[N] = {}, oddG[N] = {}, oddB[N] = {};
  bool anyOutside = false;  // lanes past the right or bottom edge (blocks at the frame's edges)
  for (int i = 0; i < N; ++i) taken[i] = 0, converged[i] = pixel[i] < 0, anyOutside |= pixel[i] < 0;
  // Keys for each sample's random numbers; only sampled (area) lights draw any.
  std::uint64_t key[N] = {};
  for (int sIdx = 0; sIdx < S; ++sIdx) {
    if (adaptive) {
      bool all = true;
      for (int i = 0; i < N; ++i) all &= converged[i];
      if (all) break;
    }
    RayHitPacket camPacket;
    RayPacket& cam = camPacket.ray;
    alignas(64) float radiance[3][N] = {};
    const glm::vec2 base = s.samplePattern[static_cast<size_t>(sIdx)];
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
    if (anyOutside || adaptive)
      for (int i = 0; i < N; ++i)
        if (converged[i]) cam.setInactive(i);  // past the right or bottom edge, or done
    if (s.path) pathTracer.trace(camPacket, static_cast<std::uint32_t>(sIdx), pixelKey, radiance, sums);
    else tracer.trace(camPacket, one, 0, key, radiance, &sums);
    // (A lane that takes no sample has radiance 0: adding it changes no bit.)
    for (int i = 0; i < N; ++i) {
      sums.r[i] += radiance[0][i];
      sums.g[i] += radiance[1][i];
      sums.b[i] += radiance[2][i];
    }
    if (!adaptive) continue;
    const int n = sIdx + 1;
    for (int i = 0; i < N; ++i) {
      if (converged[i]) continue;
      taken[i] = n;
      if (sIdx & 1) oddR[i] += radiance[0][i], oddG[i] += radiance[1][i], oddB[i] += radiance[2][i];
      if (n < s.minSamples || n % 4 != 0) continue;
      const float invN = 1.0f / static_cast<float>(n);
      const float difference = (std::abs(sums.r[i] - 2 * oddR[i]) + std::abs(sums.g[i] - 2 * oddG[i]) + std::abs(sums.b[i] - 2 * oddB[i])) * invN;
      const float scale = std::sqrt(std::max(0.0f, sums.r[i] + sums.g[i] + sums.b[i]) * invN);
      converged[i] = difference / (0.0001f + scale) < s.noiseThreshold;
    }
  }
  for (int i = 0; i < N; ++i) {
    if (pixel[i] < 0) continue;
    const float inv = 1.0f / static_cast<float>(adaptive ? taken[i] : S);
    const size_t p = static_cast<size_t>(pixel[i]);
    if (!fb.samples.empty()) fb.samples[p] = static_cast<float>(adaptive ? taken[i] : S);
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
