// render.integrator: path (integrator.h). Unidirectional path tracing: the lanes of a
// packet bounce together, one packet per bounce (a wavefront of 16 paths), with
// next-event estimation, multiple importance sampling against the BSDF, and Russian
// roulette. Per vertex of a path: the light it reached
// (area lights, the sky, emitting surfaces; weighted by MIS against light sampling), light
// samples (each area light, the emitters, and one of the point and directional lights and
// the sky: pickedLight; weighted against BSDF sampling), then one BSDF sample to go on.
//
// The BSDF (scenes/README.md, "Under the path integrator"): with r = reflectivity and
// s = specular, a mirror takes r of the energy; of the rest, the glossy lobe takes s and
// the diffuse lobe (colour / π) 1 - s. The glossy lobe is the Blinn-Phong distribution of
// half vectors, D(h) = (e + 1) / (2π) (n·h)^e, as a BRDF that importance sampling
// reproduces exactly: f·cosθi = D(h) / (4 wo·h). Its albedo is the chance that the
// mirrored direction stays above the surface (the table in scenes/README.md), so no
// material reflects more than it receives.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>

#include "trace/integrator.h"
#include "trace/sampling.h"
#include "trace/surface_packet.h"

namespace spindle::SPINDLE_KERNEL_NS {

namespace {

constexpr float kPi = 3.14159265358979f;
constexpr float kTwoPi = 6.28318530717959f;

// Lane loops (one iteration per lane of a packet) are straight-line arithmetic with
// selects, so that the compiler vectorises them: what they call is always inlined.
#define SPINDLE_LANE __attribute__((always_inline)) inline
#define SPINDLE_LANE_LAMBDA __attribute__((always_inline))

// Small vector arithmetic of our own: the kernels call no glm function (kernel_symbols.sh).
struct V3 {
  float x, y, z;
};
SPINDLE_LANE V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
SPINDLE_LANE V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
SPINDLE_LANE V3 operator*(float k, V3 a) { return {k * a.x, k * a.y, k * a.z}; }
SPINDLE_LANE float dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
SPINDLE_LANE V3 normalized(V3 a) { return (1.0f / std::sqrt(dot(a, a))) * a; }
SPINDLE_LANE V3 v3(const glm::vec3& v) { return {v.x, v.y, v.z}; }

/// The power heuristic's weight (β = 2) of a strategy of density a against one of b.
SPINDLE_LANE float powerHeuristic(float a, float b) {
  const float r = b / a;
  return selectF(a > 0, 1 / (1 + r * r), 0.0f);
}

/// Neither infinite nor NaN (std::isfinite does not vectorise).
SPINDLE_LANE bool finiteF(float x) { return std::abs(x) <= 3.40282347e38f; }

SPINDLE_LANE float maxOf(const float c[3]) { return std::max(c[0], std::max(c[1], c[2])); }

/// render.clamp: light from the second bounce on (`indirect`) scaled down so that its
/// largest channel is at most `clamp` (0: off).
SPINDLE_LANE void clampIndirect(float c[3], bool indirect, float clamp) {
  const float m = maxOf(c), k = clamp / m;
  const bool cap = indirect & (clamp > 0) & (m > clamp);
  for (int ch = 0; ch < 3; ++ch) c[ch] = selectF(cap, c[ch] * k, c[ch]);
}

/// x^y for x in [0, 1] and y >= 0, as 2^(y·log2 x), in plain float arithmetic and bit
/// operations (relative error about 1e-6 for the lobe's exponents): libm's powf picks
/// FMA or non-FMA code by the CPU, and frames must be the same bits on every machine.
SPINDLE_LANE float powPlain(float x, float y) {
  const bool tiny = !(x > 1.17549435e-38f);  // 0 (or a denormal) to a power
  std::uint32_t bits = std::bit_cast<std::uint32_t>(x);
  int exponent = static_cast<int>((bits >> 23) & 255u) - 127;
  bits = (bits & 0x007fffffu) | 0x3f800000u;
  float m = std::bit_cast<float>(bits);  // x = m · 2^exponent, m in [1, 2)
  const bool high = m > 1.41421356f;
  m = high ? m * 0.5f : m;
  exponent += high ? 1 : 0;
  // ln m = 2 atanh(t), t = (m - 1)/(m + 1), |t| < 0.172: the series to t⁹.
  const float t = (m - 1) / (m + 1), t2 = t * t;
  const float ln = 2 * t * (1 + t2 * (1.0f / 3 + t2 * (1.0f / 5 + t2 * (1.0f / 7 + t2 * (1.0f / 9)))));
  float e = y * (static_cast<float>(exponent) + ln * 1.44269504088896341f);  // y·log2 x <= 0
  const bool under = !(e > -126);  // NaN too
  e = e > 0 ? 0.0f : e;            // x = 1 within rounding
  e = selectF(under, -126.5f, e);  // keeps the conversions below in range; the result is 0
  // 2^e = 2^i · √2 · e^(g), g = (f - 1/2)·ln 2, |g| <= 0.347: the series to g⁷.
  const int i = static_cast<int>(e) - (static_cast<float>(static_cast<int>(e)) > e ? 1 : 0);  // floor
  const float g = (e - static_cast<float>(i) - 0.5f) * 0.693147180559945309f;
  const float eg = 1 + g * (1 + g * (0.5f + g * (1.0f / 6 + g * (1.0f / 24 + g * (1.0f / 120 + g * (1.0f / 720 + g * (1.0f / 5040)))))));
  const float scale = std::bit_cast<float>(static_cast<std::uint32_t>(i + 127) << 23);
  const float r = scale * (1.41421356237309505f * eg);
  return selectF(tiny, y > 0 ? 0.0f : 1.0f, selectF(under, 0.0f, r));
}

/// cos and sin of 2π·u for u in [0, 1): a quadrant, then Taylor series to the 11th power
/// on [0, π/2) (error under 1e-7), in plain float arithmetic: cheaper than libm's, and the
/// same bits on every CPU (libm picks its code by the CPU, FMA or not).
struct CosSin {
  float c, s;
};
SPINDLE_LANE CosSin cosSin2Pi(float u) {
  const float x4 = 4 * u;
  const int whole = static_cast<int>(x4), q = whole & 3;
  const float t = (x4 - static_cast<float>(whole)) * 1.57079632679489662f, t2 = t * t;
  const float s = t * (1 + t2 * (-1.0f / 6 + t2 * (1.0f / 120 + t2 * (-1.0f / 5040 + t2 * (1.0f / 362880 + t2 * (-1.0f / 39916800))))));
  const float c = 1 + t2 * (-0.5f + t2 * (1.0f / 24 + t2 * (-1.0f / 720 + t2 * (1.0f / 40320 + t2 * (-1.0f / 3628800 + t2 * (1.0f / 479001600))))));
  // Quadrants 0-3: (c, s), (-s, c), (-c, -s), (s, -c).
  const bool odd = (q & 1) != 0;
  const float cq = odd ? s : c, sq = odd ? c : s;
  return {((q == 1) | (q == 2)) ? -cq : cq, q >= 2 ? -sq : sq};
}

/// The ground's side a point is on: 0 no ground, 1 above it, 2 below. A ground plane
/// hides the half of the sky on its other side, so the sky's sampling keeps to the half
/// a point can see.
enum Side { kBoth = 0, kAbove = 1, kBelow = 2 };
SPINDLE_LANE int sideOf(const TracerScene& s, const SurfacePacket& sp, int i) {
  // (kBoth is 0: a product, as a select on a loop-invariant bool does not vectorise)
  return (sp.oz[i] > s.groundHeight ? kAbove : kBelow) * static_cast<int>(s.ground);
}

/// Duff et al.'s branch-free orthonormal basis (t, b) around the unit vector n.
struct Basis {
  V3 t, b;
};
SPINDLE_LANE Basis basisAround(V3 n) {
  const float sign = std::copysign(1.0f, n.z), a = -1.0f / (sign + n.z), bb = n.x * n.y * a;
  return {{1 + sign * n.x * n.x * a, sign * bb, -sign * n.x}, {bb, sign + n.y * n.y * a, -n.y}};
}

/// 1 - cos of the half-angle of the cone that a sphere of radius² r2 at distance² dc2
/// subtends, in the form that stays exact for small spheres: the cone's solid angle / 2π.
inline float coneOneMinusCos(float r2, float dc2) {
  const float sinMax2 = r2 / dc2, cosMax = std::sqrt(1 - sinMax2);
  return sinMax2 / (1 + cosMax);
}

/// The density (solid angle) with which light sampling picks a point of an emitter seen
/// at distance² d2 and cosine cosE: the emitter's pick over its area, to solid angle.
inline float emitterPdf(const Emitter& em, float d2, float cosE) { return em.pick / em.area * d2 / cosE; }

// Lane i of a packet's surfaces: the shading and geometric normals, towards the viewer.
SPINDLE_LANE V3 shadingNormal(const SurfacePacket& sp, int i) { return {sp.nx[i], sp.ny[i], sp.nz[i]}; }
SPINDLE_LANE V3 geometricNormal(const SurfacePacket& sp, int i) { return {sp.gx[i], sp.gy[i], sp.gz[i]}; }
SPINDLE_LANE V3 towardsViewer(const SurfacePacket& sp, int i) { return {sp.wx[i], sp.wy[i], sp.wz[i]}; }

/// The BSDF of lane i's surface (see the top of this file) towards wi: f·cosθi of the
/// diffuse and glossy lobes, and the density with which scatter() picks wi (solid angle;
/// the mirror's share never picks it). Zero below the shading or geometric surface.
struct BsdfValue {
  float fcos[3], pdf;
};
SPINDLE_LANE BsdfValue evalBsdf(const SurfacePacket& sp, int i, V3 wi) {
  const V3 n = shadingNormal(sp, i), wo = towardsViewer(sp, i);
  const float spec = sp.spec[i], expo = sp.expo[i];
  const float cosI = dot(n, wi);
  const bool above = (cosI > 0) & (dot(geometricNormal(sp, i), wi) > 0);
  const float diffuse = (1 - spec) * cosI * (1 / kPi);
  const V3 h = normalized(wo + wi);
  const float nh = std::max(0.0f, dot(n, h)), oh = dot(wo, h);
  const float lobe = spec * (expo + 1) * (0.5f / kPi) * powPlain(nh, expo) / (4 * oh);
  const float glossy = selectF((spec > 0) & (oh > 0), lobe, 0.0f);
  const float keep = 1 - sp.refl[i];
  const float albedo[3] = {sp.ar[i], sp.ag[i], sp.ab[i]};
  BsdfValue v;
  for (int c = 0; c < 3; ++c) v.fcos[c] = selectF(above, keep * (albedo[c] * diffuse + glossy), 0.0f);
  v.pdf = selectF(above, keep * (diffuse + glossy), 0.0f);
  return v;
}

/// An area light seen from o: a sampled direction, the distance, and the density.
struct AreaSample {
  V3 wi;
  float distance, pdf;
};

bool sampleArea(const Light& l, V3 o, float u1, float u2, AreaSample& out) {
  if (l.shape == AreaShape::Rectangle) {
    const V3 q = v3(l.position) + (u1 - 0.5f) * v3(l.edgeU) + (u2 - 0.5f) * v3(l.edgeV);
    const V3 d = q - o;
    const float d2 = dot(d, d), dist = std::sqrt(d2);
    out.wi = (1 / dist) * d;
    const float cosL = -dot(out.wi, v3(l.direction));
    if (!(cosL > 0)) return false;
    out.distance = dist, out.pdf = d2 / (l.area * cosL);
    return std::isfinite(out.pdf);
  }
  // Sphere: uniform in the cone it subtends.
  const V3 toC = v3(l.position) - o;
  const float dc2 = dot(toC, toC), r2 = l.radius * l.radius;
  if (!(dc2 > r2 * 1.0002f)) return false;  // inside, or on it
  const float dc = std::sqrt(dc2), oneMinusCosMax = coneOneMinusCos(r2, dc2);
  const float cosT = 1 - u1 * oneMinusCosMax, sinT = std::sqrt(std::max(0.0f, 1 - cosT * cosT));
  const CosSin phi = cosSin2Pi(u2);
  const V3 w = (1 / dc) * toC;
  const Basis frame = basisAround(w);
  out.wi = normalized((sinT * phi.c) * frame.t + (sinT * phi.s) * frame.b + cosT * w);
  const float proj = dot(toC, out.wi);
  out.distance = proj - std::sqrt(std::max(0.0f, proj * proj - (dc2 - r2)));
  out.pdf = 1 / (kTwoPi * oneMinusCosMax);
  return out.distance > 0;
}

/// Where a ray from o along d meets an area light's emitting side before tMax: the
/// distance, and the density with which sampleArea() would have picked d from o.
bool hitArea(const Light& l, V3 o, V3 d, float tMax, float& t, float& pdf) {
  if (l.shape == AreaShape::Rectangle) {
    const V3 n = v3(l.direction);
    const float cosL = -dot(d, n);
    if (!(cosL > 0)) return false;  // its back, or edge-on
    t = dot(v3(l.position) - o, n) / -cosL;
    if (!(t > 0 && t < tMax)) return false;
    const V3 q = (o + t * d) - v3(l.position);
    const float eu2 = dot(v3(l.edgeU), v3(l.edgeU)), ev2 = dot(v3(l.edgeV), v3(l.edgeV));
    const float qu = dot(q, v3(l.edgeU)), qv = dot(q, v3(l.edgeV));  // |edge| x the offset along it
    if (!(std::abs(qu) <= 0.5f * eu2 && std::abs(qv) <= 0.5f * ev2)) return false;
    pdf = t * t / (l.area * cosL);
    return std::isfinite(pdf);
  }
  const V3 oc = o - v3(l.position);
  const float r2 = l.radius * l.radius, dc2 = dot(oc, oc);
  if (!(dc2 > r2 * 1.0002f)) return false;
  const float bq = dot(oc, d), disc = bq * bq - (dc2 - r2);
  if (!(disc >= 0)) return false;
  t = -bq - std::sqrt(disc);
  if (!(t > 0 && t < tMax)) return false;
  pdf = 1 / (kTwoPi * coneOneMinusCos(r2, dc2));
  return true;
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
  void pick(const SurfacePacket& sp, int depth, std::uint32_t sample, Paths& __restrict p, Pick& __restrict k) const;
  void skySample(const Pick& k, LightLanes& __restrict out) const;
  void pickedLightSamples(const SurfacePacket& sp, const Pick& k, LightLanes& __restrict out) const;
  bool scatter(const SurfacePacket& sp, int depth, std::uint32_t sample, Paths& __restrict p, RayPacket& __restrict next) const;
  template <class SampleLane>
  void nextEvent(const SurfacePacket& sp, const Paths& p, bool indirect, float n, SampleLane&& sampleLane, float radiance[3][N]);
  float envPdf(float dz, int side) const;
  void envHalves(int side, float& up, float& low) const;

  const TracerScene& s_;
  const FrameData& f_;
  FrameStats& stats_;
  SurfaceDecoder decoder_;
  // The sky as a light: its luminance is a + c·z above the horizon and a below.
  float envA_ = 0, envC_ = 0;
};


/// Each lane's path so far, and the tangent frame of its current vertex.
struct PathIntegrator::Paths {
  float T[3][N];           // throughput: what the light reaching the current vertex is worth
  std::int32_t alive[N];   // 0 or 1
  float pdf[N];            // the BSDF density of the direction that reached here (0: camera or mirror)
  std::int32_t delta[N];   // reached by the camera or a mirror: what it meets counts in full
  std::int32_t side[N];    // the side of the ground the last vertex was on
  float skyPick[N];        // the chance that light sampling picked the sky there (pickedLight)
  std::uint64_t key[N];    // the pixel's key: the seeds of its pads
  float tx[N], ty[N], tz[N], bx[N], by[N], bz[N];  // the tangent frame around the shading normal
};

/// One light's sample for one lane: towards wi, as far as tfar, the light arriving
/// divided by the sample's density (Li), and that density (0: a delta light).
struct LightLane {
  bool ok;
  V3 wi;
  float tfar, Li[3], pl;
};

/// A packet's light samples, one per lane, as LightLane's fields.
struct PathIntegrator::LightLanes {
  alignas(64) float wx[N], wy[N], wz[N], tfar[N], Li[3][N], pl[N];
  std::int32_t ok[N];
};

PathIntegrator::PathIntegrator(const TracerScene& s, const FrameData& f, FrameStats& stats) : s_(s), f_(f), stats_(stats), decoder_(s, f) {
  const glm::vec3 &top = s.background.top, &bottom = s.background.bottom;
  envA_ = (bottom.x + bottom.y + bottom.z) * (1.0f / 3);
  envC_ = (top.x + top.y + top.z) * (1.0f / 3) - envA_;
}

/// The sky's luminance integrated over its upper and lower halves (over 2π), as far as
/// a point on `side` of the ground sees them.
SPINDLE_LANE void PathIntegrator::envHalves(int side, float& up, float& low) const {
  up = selectF(side == kBelow, 0.0f, envA_ + 0.5f * envC_);
  low = selectF(side == kAbove, 0.0f, envA_);
}

/// The density with which light sampling picks a sky direction of height dz from a
/// point on `side` of the ground: proportional to the sky's luminance over the half
/// (or the whole) it can see. 0: the sky is not light-sampled there (black).
SPINDLE_LANE float PathIntegrator::envPdf(float dz, int side) const {
  float up, low;
  envHalves(side, up, low);
  const float total = up + low;
  const bool hidden = ((side == kAbove) & (dz < 0)) | ((side == kBelow) & (dz > 0));
  const float y = selectF(dz > 0, envA_ + envC_ * std::min(dz, 1.0f), envA_);
  return selectF((total > 0) & !hidden, y / (kTwoPi * total), 0.0f);
}

void PathIntegrator::traceSample(RayHitPacket& camera, std::uint32_t sample, const PixelBlock& pixels, float radiance[3][N],
                                 FilmBlock& film) {
  Paths p;
  for (int i = 0; i < N; ++i) {
    p.T[0][i] = p.T[1][i] = p.T[2][i] = 1;
    p.alive[i] = camera.ray.valid[i] != 0;
    p.pdf[i] = 0, p.delta[i] = 1, p.side[i] = kBoth, p.skyPick[i] = 1;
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
    emitted(packet->ray, sp, depth, p, radiance);
    // The last ray goes out for the light it meets only (max_depth + 1 scattering events).
    if (depth > s_.maxDepth) return;
    std::int32_t any = 0;
    for (int i = 0; i < N; ++i) {
      p.alive[i] = p.alive[i] & (sp.hit[i] != 0);
      any |= p.alive[i];
      const Basis frame = basisAround(shadingNormal(sp, i));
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
  const bool skySeen = depth > 0 || !s_.transparentFilm;
  const Background sky = s_.background;
  alignas(64) float fromSky[3][N];  // then added: radiance may alias nothing it reads
  for (int i = 0; i < N; ++i) {
    const bool miss = (p.alive[i] != 0) & (sp.hit[i] == 0) & skySeen;
    const float dz = rays.dz[i];
    const glm::vec3 L = sky.at(dz);
    const float w = selectF(depth == 0, 1.0f, weight(i, p.skyPick[i] * envPdf(dz, p.side[i])));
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
  const bool lightOnly = s_.lightSampling == LightSampling::Light;
  const float clamp = s_.clamp, groundHeight = s_.groundHeight;
  const bool ground = s_.ground;
  alignas(64) float contrib[3][N];
  RayPacket shadow;
  for (int i = 0; i < N; ++i) {
    const LightLane l = sampleLane(i);
    const BsdfValue f = evalBsdf(sp, i, l.wi);
    const bool some = (f.fcos[0] != 0) | (f.fcos[1] != 0) | (f.fcos[2] != 0);
    // Delta lights (pl = 0) and pure mirrors have no rival strategy.
    const float w = selectF(!(l.pl > 0) | !(f.pdf > 0) | lightOnly, 1.0f, powerHeuristic(n * l.pl, f.pdf));
    float c[3];
    for (int ch = 0; ch < 3; ++ch) c[ch] = p.T[ch][i] * f.fcos[ch] * l.Li[ch] * w;
    clampIndirect(c, indirect, clamp);
    const bool finite = finiteF(c[0] + c[1] + c[2]), hidden = groundBetween(ground, groundHeight, sp.oz[i], l.wi.z, l.tfar);
    const bool ok = (p.alive[i] != 0) & l.ok & some & finite & !hidden;
    rayLane(sp, i, ok, l.wi.x, l.wi.y, l.wi.z, l.tfar, shadow);
    for (int ch = 0; ch < 3; ++ch) contrib[ch][i] = c[ch];
  }
  addUnblocked(*s_.accel, shadow, contrib, radiance, stats_);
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
          AreaSample a{};
          const bool ok = sampleArea(l, V3{sp.ox[i], sp.oy[i], sp.oz[i]}, u.u[0], u.u[1], a);
          const float k1 = 1 / (a.pdf * static_cast<float>(n));
          return LightLane{ok, a.wi, a.distance * (1 - 1e-4f), {l.radiance.x * k1, l.radiance.y * k1, l.radiance.z * k1}, a.pdf};
        }, radiance);
      }
    }

  // Emitting objects: one of them by its power, a triangle by its area, a point on it.
  if (mode != LightSampling::Bsdf && !f_.emitters.empty()) {
    nextEvent(sp, p, indirect, 1, [&](int i) {
      LightLane none{false, {0, 0, 1}, 0, {0, 0, 0}, 0};
      if (!p.alive[i]) return none;
      const sobol::Pad u = sobol::pad(sample, padSeed(p.key[i], kPadEmitter, depth));
      size_t e = 0;
      for (float acc = f_.emitters[0].pick; e + 1 < f_.emitters.size() && !(u.u[0] < acc); acc += f_.emitters[++e].pick) {
      }
      const Emitter& em = f_.emitters[e];
      // A triangle by area: a slot of the alias table, then its coin (u1's fraction).
      const size_t n = em.keep.size();
      const float slot = u.u[1] * static_cast<float>(n);
      const size_t k = std::min(n - 1, static_cast<size_t>(slot));
      const size_t lo = slot - static_cast<float>(k) < em.keep[k] ? k : em.alias[k];
      const float su = std::sqrt(u.u[2]), b1 = su * (1 - u.u[3]), b2 = su * u.u[3];
      const V3 e1 = v3(em.edge1[lo]), e2 = v3(em.edge2[lo]);
      const V3 x = (v3(em.corner[lo]) + b1 * e1) + b2 * e2;
      const V3 nrm{e1.y * e2.z - e1.z * e2.y, e1.z * e2.x - e1.x * e2.z, e1.x * e2.y - e1.y * e2.x};
      const V3 d = x - V3{sp.ox[i], sp.oy[i], sp.oz[i]};
      const float d2 = dot(d, d), dist = std::sqrt(d2);
      if (!(dist > 0)) return none;
      const V3 wi = (1 / dist) * d;
      const float cosE = std::abs(dot(nrm, wi)) / std::sqrt(dot(nrm, nrm));
      if (!(cosE > 0)) return none;
      const float pl = emitterPdf(em, d2, cosE);
      return LightLane{true, wi, dist * (1 - 1e-4f), {em.emission.x / pl, em.emission.y / pl, em.emission.z / pl}, pl};
    }, radiance);
  }

  LightLanes picks;
  pickedLight(sp, depth, sample, p, picks);
  nextEvent(sp, p, indirect, 1, [&](int i) SPINDLE_LANE_LAMBDA {
    return LightLane{picks.ok[i] != 0, {picks.wx[i], picks.wy[i], picks.wz[i]}, picks.tfar[i],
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
  // (sideOf and envHalves, spelt out in the form that vectorises here)
  const bool ground = s_.ground;
  const float groundHeight = s_.groundHeight, upper = envA_ + 0.5f * envC_, lower = envA_;
  for (int i = 0; i < N; ++i) {
    const bool above = ground & (sp.oz[i] > groundHeight), below = ground & !(sp.oz[i] > groundHeight);
    const float a = selectF(below, 0.0f, upper), b = selectF(above, 0.0f, lower);
    k.side[i] = static_cast<std::int32_t>(above) * kAbove + static_cast<std::int32_t>(below) * kBelow;
    k.up[i] = a, k.low[i] = b;
    // Its light reflected: the BSDF's albedo (the glossy lobe's taken as 1) times the
    // irradiance / π of the halves the normal faces.
    const float albedo = (1 - sp.refl[i]) * ((1 - sp.spec[i]) * (sp.ar[i] + sp.ag[i] + sp.ab[i]) * (1.0f / 3) + sp.spec[i]);
    k.estSky[i] = albedo * (a * (0.5f + 0.5f * sp.nz[i]) + b * (0.5f - 0.5f * sp.nz[i]));
  }
  if (s_.lightSampling == LightSampling::Bsdf)
    for (int i = 0; i < N; ++i) k.estSky[i] = 0;
}

/// A point or directional light's estimate at each lane: the light it reflects,
/// unshadowed (its contribution, but for the path's throughput).
void PathIntegrator::lightEstimate(const SurfacePacket& sp, const Light& l, float* __restrict out) const {
  auto reflected = [&](int i, V3 wi) SPINDLE_LANE_LAMBDA {
    const BsdfValue f = evalBsdf(sp, i, wi);
    return (f.fcos[0] * l.power.x + f.fcos[1] * l.power.y + f.fcos[2] * l.power.z) * (1.0f / 3);
  };
  if (l.type == LightType::Point) {
    for (int i = 0; i < N; ++i) {
      const PointLightGeometry g = pointLightGeometry(l.position, sp.px[i], sp.py[i], sp.pz[i]);
      out[i] = selectF(g.d2 > 0, reflected(i, {g.wix, g.wiy, g.wiz}) * (g.invD * g.invD), 0.0f);
    }
  } else {
    const V3 wi = -1.0f * v3(l.direction);
    for (int i = 0; i < N; ++i) out[i] = reflected(i, wi);
  }
}

/// The pick of each lane: the candidates in one order, the sky (index 0), then the point
/// and directional lights (1 + their index), each with the chance of its estimate.
void PathIntegrator::pick(const SurfacePacket& sp, int depth, std::uint32_t sample, Paths& __restrict p, Pick& __restrict k) const {
  const std::vector<Light>& lights = s_.lights;
  auto delta = [&](const Light& l) { return l.type == LightType::Point || l.type == LightType::Directional; };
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
  const float envA = envA_, envC = envC_;
  const Background sky = s_.background;
  for (int i = 0; i < N; ++i) {
    // Above: z in [0, 1] with density ∝ a + c·z, the inverse of its quadratic CDF in the
    // form that stays exact as c goes to 0. Below: uniform.
    const float pUp = k.up[i] / (k.up[i] + k.low[i]);
    const float v = k.u[0][i] / pUp, K = envA + 0.5f * envC;
    const float root = envA + std::sqrt(std::max(0.0f, envA * envA + 2 * envC * v * K));
    const float zUp = selectF(root > 0, std::min(1.0f, 2 * v * K / root), 0.0f);
    const float z = selectF(k.u[0][i] < pUp, zUp, -(k.u[0][i] - pUp) / (1 - pUp));
    const float r = std::sqrt(std::max(0.0f, 1 - z * z));
    const CosSin phi = cosSin2Pi(k.u[1][i]);
    const float pdf = envPdf(z, k.side[i]);
    const glm::vec3 L = sky.at(z);
    out.ok[i] = (k.up[i] + k.low[i] > 0) & (pdf > 0);
    out.wx[i] = r * phi.c, out.wy[i] = r * phi.s, out.wz[i] = z, out.tfar[i] = 1e30f;
    out.Li[0][i] = L.x / pdf, out.Li[1][i] = L.y / pdf, out.Li[2][i] = L.z / pdf, out.pl[i] = pdf;
  }
}

/// Where a lane picked a point or directional light: that light's sample in place of the sky's.
void PathIntegrator::pickedLightSamples(const SurfacePacket& sp, const Pick& k, LightLanes& __restrict out) const {
  float(&wx)[N] = out.wx, (&wy)[N] = out.wy, (&wz)[N] = out.wz, (&tfar)[N] = out.tfar, (&pl)[N] = out.pl;
  float(&Li)[3][N] = out.Li;
  std::int32_t(&ok)[N] = out.ok;
  for (size_t l = 0; l < s_.lights.size(); ++l) {
    const Light& light = s_.lights[l];
    const std::int32_t index = static_cast<std::int32_t>(l + 1);
    if (light.type == LightType::Point) {
      for (int i = 0; i < N; ++i) {
        const bool mine = k.chosen[i] == index;
        const PointLightGeometry g = pointLightGeometry(light.position, sp.px[i], sp.py[i], sp.pz[i]);
        const float e = g.invD * g.invD;
        ok[i] = mine ? static_cast<std::int32_t>(g.d2 > 0) : ok[i];
        wx[i] = selectF(mine, g.wix, wx[i]), wy[i] = selectF(mine, g.wiy, wy[i]), wz[i] = selectF(mine, g.wiz, wz[i]);
        tfar[i] = selectF(mine, g.d2 * g.invD * (1 - 1e-4f), tfar[i]), pl[i] = selectF(mine, 0.0f, pl[i]);
        Li[0][i] = selectF(mine, light.power.x * e, Li[0][i]), Li[1][i] = selectF(mine, light.power.y * e, Li[1][i]);
        Li[2][i] = selectF(mine, light.power.z * e, Li[2][i]);
      }
    } else if (light.type == LightType::Directional) {
      const V3 wi = -1.0f * v3(light.direction);
      for (int i = 0; i < N; ++i) {
        const bool mine = k.chosen[i] == index;
        ok[i] = mine ? 1 : ok[i];
        wx[i] = selectF(mine, wi.x, wx[i]), wy[i] = selectF(mine, wi.y, wy[i]), wz[i] = selectF(mine, wi.z, wz[i]);
        tfar[i] = selectF(mine, 1e30f, tfar[i]), pl[i] = selectF(mine, 0.0f, pl[i]);
        Li[0][i] = selectF(mine, light.power.x, Li[0][i]), Li[1][i] = selectF(mine, light.power.y, Li[1][i]);
        Li[2][i] = selectF(mine, light.power.z, Li[2][i]);
      }
    }
  }
}

bool PathIntegrator::scatter(const SurfacePacket& sp, int depth, std::uint32_t sample, Paths& __restrict p, RayPacket& __restrict next) const {
  std::uint32_t seed[N];
  for (int i = 0; i < N; ++i) seed[i] = sobol::foldSeed(padSeed(p.key[i], kPadBsdf, depth));
  // Russian roulette before a path's third vertex and on: it goes on with the chance of
  // its throughput's largest channel (when under 1), and is worth that much more.
  const bool roulette = depth >= 1;
  std::int32_t any = 0;
  for (int i = 0; i < N; ++i) {
    const sobol::Pad u = sobol::padFolded(sample, seed[i]);
    const V3 n = shadingNormal(sp, i), wo = towardsViewer(sp, i);
    const V3 t{p.tx[i], p.ty[i], p.tz[i]}, b{p.bx[i], p.by[i], p.bz[i]};
    const float refl = sp.refl[i], spec = sp.spec[i], expo = sp.expo[i];
    auto local = [&](float x, float y, float z) SPINDLE_LANE_LAMBDA { return x * t + y * b + z * n; };
    // The three lobes' directions; uLobe = u2 picks one. The mirror: f / pdf = r / r.
    const V3 d = -1.0f * wo;
    const V3 mirrored = normalized(d - (2 * dot(d, n)) * n);
    const CosSin phi = cosSin2Pi(u.u[1]);
    // Glossy: a half vector from D, mirrored.
    const float cosH = powPlain(u.u[0], 1 / (expo + 1)), sinH = std::sqrt(std::max(0.0f, 1 - cosH * cosH));
    const V3 h = local(sinH * phi.c, sinH * phi.s, cosH);
    const float oh = dot(wo, h);
    const V3 glossyDir = (2 * oh) * h - wo;
    // Diffuse: cosine-weighted.
    const float r = std::sqrt(u.u[0]);
    const V3 diffuseDir = local(r * phi.c, r * phi.s, std::sqrt(std::max(0.0f, 1 - u.u[0])));
    const bool mirror = u.u[2] < refl;
    const bool glossy = !mirror & ((u.u[2] - refl) < spec * (1 - refl));
    const V3 wi{selectF(mirror, mirrored.x, selectF(glossy, glossyDir.x, diffuseDir.x)),
                selectF(mirror, mirrored.y, selectF(glossy, glossyDir.y, diffuseDir.y)),
                selectF(mirror, mirrored.z, selectF(glossy, glossyDir.z, diffuseDir.z))};
    const BsdfValue f = evalBsdf(sp, i, wi);
    float w[3];
    for (int c = 0; c < 3; ++c) w[c] = selectF(mirror, 1.0f, f.fcos[c] / f.pdf);
    const bool finiteDir = finiteF(wi.x + wi.y + wi.z), finiteWeight = finiteF(w[0] + w[1] + w[2]);
    const bool mirrorOk = (dot(wi, geometricNormal(sp, i)) > 0) & finiteDir;
    const bool lobeOk = (!glossy | (oh > 0)) & (f.pdf > 0) & finiteWeight;
    const bool sampled = (mirror & mirrorOk) | (!mirror & lobeOk);
    float T[3];
    for (int c = 0; c < 3; ++c) T[c] = p.T[c][i] * w[c];
    const float m = std::max(T[0], std::max(T[1], T[2]));
    const bool rr = roulette & (m < 1);
    const bool goesOn = (p.alive[i] != 0) & sampled & (!rr | (u.u[3] < m));
    for (int c = 0; c < 3; ++c) p.T[c][i] = selectF(rr, T[c] / m, T[c]);
    p.alive[i] = goesOn;
    p.pdf[i] = selectF(mirror, 0.0f, f.pdf), p.delta[i] = mirror;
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
