// render.integrator: path (path_tracer.h). Per vertex of a path: the light it reached
// (area lights, the sky, emitting surfaces; weighted by MIS against light sampling), a
// sample of every light (weighted against BSDF sampling), then one BSDF sample to go on.
//
// The BSDF (scenes/README.md, "Under the path integrator"): with r = reflectivity and
// s = specular, a mirror takes r of the energy; of the rest, the glossy lobe takes s and
// the diffuse lobe (colour / π) 1 - s. The glossy lobe is the Blinn-Phong distribution of
// half vectors, D(h) = (e + 1) / (2π) (n·h)^e, as a BRDF that importance sampling
// reproduces exactly: f·cosθi = D(h) / (4 wo·h). Its albedo is the chance that the
// mirrored direction stays above the surface (the table in scenes/README.md), so no
// material reflects more than it receives.
#include "trace/path_tracer.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "trace/sampling.h"

namespace spindle::SPINDLE_KERNEL_NS {

namespace {

constexpr float kPi = 3.14159265358979f;
constexpr float kTwoPi = 6.28318530717959f;

// Small vector arithmetic of our own: the kernels call no glm function (kernel_symbols.sh).
struct V3 {
  float x, y, z;
};
inline V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline V3 operator*(float k, V3 a) { return {k * a.x, k * a.y, k * a.z}; }
inline float dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline V3 normalized(V3 a) { return (1.0f / std::sqrt(dot(a, a))) * a; }
inline V3 v3(const glm::vec3& v) { return {v.x, v.y, v.z}; }

/// The power heuristic's weight (β = 2) of a strategy of density a against one of b.
inline float powerHeuristic(float a, float b) {
  if (!(a > 0)) return 0;
  const float r = b / a;
  return 1 / (1 + r * r);
}

inline float maxOf(const float c[3]) { return std::max(c[0], std::max(c[1], c[2])); }

/// render.clamp: light from the second bounce on (`indirect`) scaled down so that its
/// largest channel is at most `clamp` (0: off).
inline void clampIndirect(float c[3], bool indirect, float clamp) {
  if (!indirect || !(clamp > 0) || !(maxOf(c) > clamp)) return;
  const float k = clamp / maxOf(c);
  for (int ch = 0; ch < 3; ++ch) c[ch] *= k;
}

/// x^y for x in [0, 1] and y >= 0, as 2^(y·log2 x), in plain float arithmetic and bit
/// operations (relative error about 1e-6 for the lobe's exponents): libm's powf picks
/// FMA or non-FMA code by the CPU, and frames must be the same bits on every machine.
inline float powPlain(float x, float y) {
  if (!(x > 1.17549435e-38f)) return y > 0 ? 0.0f : 1.0f;  // 0 (or a denormal) to a power
  std::uint32_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  int exponent = static_cast<int>((bits >> 23) & 255u) - 127;
  bits = (bits & 0x007fffffu) | 0x3f800000u;
  float m;
  std::memcpy(&m, &bits, sizeof m);  // x = m · 2^exponent, m in [1, 2)
  if (m > 1.41421356f) m *= 0.5f, exponent += 1;
  // ln m = 2 atanh(t), t = (m - 1)/(m + 1), |t| < 0.172: the series to t⁹.
  const float t = (m - 1) / (m + 1), t2 = t * t;
  const float ln = 2 * t * (1 + t2 * (1.0f / 3 + t2 * (1.0f / 5 + t2 * (1.0f / 7 + t2 * (1.0f / 9)))));
  float e = y * (static_cast<float>(exponent) + ln * 1.44269504088896341f);  // y·log2 x <= 0
  if (!(e > -126)) return 0.0f;
  if (e > 0) e = 0;  // x = 1 within rounding
  // 2^e = 2^i · √2 · e^(g), g = (f - 1/2)·ln 2, |g| <= 0.347: the series to g⁷.
  const int i = static_cast<int>(e) - (static_cast<float>(static_cast<int>(e)) > e ? 1 : 0);  // floor
  const float g = (e - static_cast<float>(i) - 0.5f) * 0.693147180559945309f;
  const float eg = 1 + g * (1 + g * (0.5f + g * (1.0f / 6 + g * (1.0f / 24 + g * (1.0f / 120 + g * (1.0f / 720 + g * (1.0f / 5040)))))));
  const std::uint32_t scaleBits = static_cast<std::uint32_t>(i + 127) << 23;
  float scale;
  std::memcpy(&scale, &scaleBits, sizeof scale);
  return scale * (1.41421356237309505f * eg);
}

/// cos and sin of 2π·u for u in [0, 1): a quadrant, then Taylor series to the 11th power
/// on [0, π/2) (error under 1e-7), in plain float arithmetic: cheaper than libm's, and the
/// same bits on every CPU (libm picks its code by the CPU, FMA or not).
struct CosSin {
  float c, s;
};
inline CosSin cosSin2Pi(float u) {
  const float x4 = 4 * u;
  const int q = static_cast<int>(x4) & 3;
  const float t = (x4 - static_cast<float>(static_cast<int>(x4))) * 1.57079632679489662f, t2 = t * t;
  const float s = t * (1 + t2 * (-1.0f / 6 + t2 * (1.0f / 120 + t2 * (-1.0f / 5040 + t2 * (1.0f / 362880 + t2 * (-1.0f / 39916800))))));
  const float c = 1 + t2 * (-0.5f + t2 * (1.0f / 24 + t2 * (-1.0f / 720 + t2 * (1.0f / 40320 + t2 * (-1.0f / 3628800 + t2 * (1.0f / 479001600))))));
  switch (q) {
    case 0: return {c, s};
    case 1: return {-s, c};
    case 2: return {-c, -s};
    default: return {s, -c};
  }
}

/// The ground's side a point is on: 0 no ground, 1 above it, 2 below. A ground plane
/// hides the half of the sky on its other side, so the sky's sampling keeps to the half
/// a point can see.
enum Side { kBoth = 0, kAbove = 1, kBelow = 2 };
inline int sideOf(const TracerScene& s, const SurfacePacket& sp, int i) {
  return !s.ground ? kBoth : sp.oz[i] > s.groundHeight ? kAbove : kBelow;
}

/// Duff et al.'s branch-free orthonormal basis (t, b) around the unit vector n.
struct Basis {
  V3 t, b;
};
inline Basis basisAround(V3 n) {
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

/// The BSDF at one surface point (see the top of this file).
struct Bsdf {
  V3 n, g, wo, t, b;  // shading and geometric normals, towards the viewer, a tangent frame
  float albedo[3];
  float spec, expo, refl;

  void setUp(const SurfacePacket& sp, int i) {
    n = {sp.nx[i], sp.ny[i], sp.nz[i]}, g = {sp.gx[i], sp.gy[i], sp.gz[i]}, wo = {sp.wx[i], sp.wy[i], sp.wz[i]};
    albedo[0] = sp.ar[i], albedo[1] = sp.ag[i], albedo[2] = sp.ab[i];
    spec = sp.spec[i], expo = sp.expo[i], refl = sp.refl[i];
    const Basis frame = basisAround(n);
    t = frame.t, b = frame.b;
  }
  V3 local(float x, float y, float z) const { return x * t + y * b + z * n; }

  /// f·cosθi of the diffuse and glossy lobes towards wi, and the density with which
  /// sample() picks wi (solid angle; the mirror's share never picks it).
  void eval(V3 wi, float fcos[3], float& pdf) const {
    fcos[0] = fcos[1] = fcos[2] = 0, pdf = 0;
    const float cosI = dot(n, wi);
    if (!(cosI > 0) || !(dot(g, wi) > 0)) return;
    const float diffuse = (1 - spec) * cosI * (1 / kPi);
    float glossy = 0;
    if (spec > 0) {
      const V3 h = normalized(wo + wi);
      const float nh = std::max(0.0f, dot(n, h)), oh = dot(wo, h);
      if (oh > 0) glossy = spec * (expo + 1) * (0.5f / kPi) * powPlain(nh, expo) / (4 * oh);
    }
    const float keep = 1 - refl;
    for (int c = 0; c < 3; ++c) fcos[c] = keep * (albedo[c] * diffuse + glossy);
    pdf = keep * (diffuse + glossy);
  }

  /// Picks a lobe by uLobe and a direction by (u1, u2). False: the path ends here.
  bool sample(float u1, float u2, float uLobe, V3& wi, float weight[3], float& pdf, bool& delta) const {
    if (uLobe < refl) {  // the mirror: f / pdf = r / r
      const V3 d = -1.0f * wo;
      wi = normalized(d - (2 * dot(d, n)) * n);
      weight[0] = weight[1] = weight[2] = 1, pdf = 0, delta = true;
      return dot(wi, g) > 0 && std::isfinite(wi.x + wi.y + wi.z);
    }
    delta = false;
    const CosSin phi = cosSin2Pi(u2);
    if ((uLobe - refl) < spec * (1 - refl)) {  // glossy: a half vector from D, mirrored
      const float cosH = powPlain(u1, 1 / (expo + 1)), sinH = std::sqrt(std::max(0.0f, 1 - cosH * cosH));
      const V3 h = local(sinH * phi.c, sinH * phi.s, cosH);
      const float oh = dot(wo, h);
      if (!(oh > 0)) return false;
      wi = (2 * oh) * h - wo;
    } else {  // diffuse: cosine-weighted
      const float r = std::sqrt(u1);
      wi = local(r * phi.c, r * phi.s, std::sqrt(std::max(0.0f, 1 - u1)));
    }
    float fcos[3];
    eval(wi, fcos, pdf);
    if (!(pdf > 0)) return false;
    for (int c = 0; c < 3; ++c) weight[c] = fcos[c] / pdf;
    return std::isfinite(weight[0] + weight[1] + weight[2]);
  }
};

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

/// Each lane's path so far.
struct PathTracer::Paths {
  float T[3][N];           // throughput: what the light reaching the current vertex is worth
  bool alive[N];
  float pdf[N];            // the BSDF density of the direction that reached here (0: camera or mirror)
  bool delta[N];           // reached by the camera or a mirror: what it meets counts in full
  std::int32_t side[N];    // the side of the ground the last vertex was on
  std::uint64_t key[N];    // the pixel's key: the seeds of its pads
  Bsdf bsdf[N];
};

PathTracer::PathTracer(const TracerScene& s, const FrameData& f, FrameStats& stats) : s_(s), f_(f), stats_(stats), decoder_(s, f) {
  const glm::vec3 &top = s.background.top, &bottom = s.background.bottom;
  envA_ = (bottom.x + bottom.y + bottom.z) * (1.0f / 3);
  envC_ = (top.x + top.y + top.z) * (1.0f / 3) - envA_;
}

/// The sky's luminance integrated over its upper and lower halves (over 2π), as far as
/// a point on `side` of the ground sees them.
void PathTracer::envHalves(int side, float& up, float& low) const {
  up = side == kBelow ? 0.0f : envA_ + 0.5f * envC_;
  low = side == kAbove ? 0.0f : envA_;
}

/// The density with which light sampling picks a sky direction of height dz from a
/// point on `side` of the ground: proportional to the sky's luminance over the half
/// (or the whole) it can see. 0: the sky is not light-sampled there (black).
float PathTracer::envPdf(float dz, int side) const {
  float up, low;
  envHalves(side, up, low);
  const float total = up + low;
  if (!(total > 0)) return 0;
  if ((side == kAbove && dz < 0) || (side == kBelow && dz > 0)) return 0;
  const float y = dz > 0 ? envA_ + envC_ * std::min(dz, 1.0f) : envA_;
  return y / (kTwoPi * total);
}

void PathTracer::trace(RayHitPacket& camera, std::uint32_t sample, const std::uint64_t pixelKey[N], float radiance[3][N],
                       PixelSums& first) {
  Paths p;
  for (int i = 0; i < N; ++i) {
    p.T[0][i] = p.T[1][i] = p.T[2][i] = 1;
    p.alive[i] = camera.ray.valid[i] != 0;
    p.pdf[i] = 0, p.delta[i] = true, p.side[i] = kBoth;
    p.key[i] = pixelKey[i];
  }
  RayHitPacket packets[2];
  RayHitPacket* packet = &camera;
  for (int depth = 0;; ++depth) {
    s_.accel->intersect(*packet, depth == 0);
    (depth == 0 ? stats_.cameraRays : stats_.secondaryRays) += static_cast<std::uint64_t>(activeLanes(packet->ray));
    SurfacePacket sp;
    decoder_.decode(packet->ray, packet->hit, sp);
    if (depth == 0) decoder_.accumulateFirst(packet->hit, sp, first);
    emitted(packet->ray, sp, depth, p, radiance);
    // The last ray goes out for the light it meets only (max_depth + 1 scattering events).
    if (depth > s_.maxDepth) return;
    bool any = false;
    for (int i = 0; i < N; ++i) {
      p.alive[i] = p.alive[i] && sp.hit[i] != 0;
      if (p.alive[i]) p.bsdf[i].setUp(sp, i);
      any |= p.alive[i];
    }
    if (!any) return;
    lightSamples(sp, depth, sample, p, radiance);
    RayHitPacket& next = packets[depth & 1];
    if (!scatter(sp, depth, sample, p, next.ray)) return;
    packet = &next;
  }
}

void PathTracer::emitted(const RayPacket& rays, const SurfacePacket& sp, int depth, Paths& p, float radiance[3][N]) const {
  // Light from the second bounce on is "indirect", what render.clamp caps.
  const bool indirect = depth >= 2;
  const LightSampling mode = s_.lightSampling;
  // The weight of what BSDF sampling found, against light sampling's density pl there.
  auto weight = [&](int i, float pl) {
    if (p.delta[i] || !(pl > 0)) return 1.0f;  // light sampling cannot find it
    if (mode == LightSampling::Light) return 0.0f;
    if (mode == LightSampling::Bsdf) return 1.0f;
    return powerHeuristic(p.pdf[i], pl);
  };
  auto add = [&](int i, float c[3]) {
    clampIndirect(c, indirect, s_.clamp);
    for (int ch = 0; ch < 3; ++ch) radiance[ch][i] += c[ch];
  };
  for (int i = 0; i < N; ++i) {
    if (!p.alive[i]) continue;
    const V3 o{rays.ox[i], rays.oy[i], rays.oz[i]}, d{rays.dx[i], rays.dy[i], rays.dz[i]};
    // Area lights are not in Embree and block nothing: a ray passes through them.
    if (depth > 0) {
      const float tSurface = sp.hit[i] ? sp.t[i] : kInf;
      for (const Light& l : s_.lights) {
        float t, pl;
        if (l.type != LightType::Area || !hitArea(l, o, d, tSurface, t, pl)) continue;
        const float n = depth == 1 ? static_cast<float>(l.samples) : 1.0f;  // the shadow rays it had
        const float w = weight(i, n * pl);
        float c[3] = {p.T[0][i] * l.radiance.x * w, p.T[1][i] * l.radiance.y * w, p.T[2][i] * l.radiance.z * w};
        add(i, c);
      }
    }
    if (!sp.hit[i]) {
      if (depth == 0 && s_.transparentFilm) continue;  // the compositor's background
      const glm::vec3 L = s_.background.at(d.z);
      const float w = depth == 0 ? 1.0f : weight(i, envPdf(d.z, p.side[i]));
      float c[3] = {p.T[0][i] * L.x * w, p.T[1][i] * L.y * w, p.T[2][i] * L.z * w};
      add(i, c);
    } else if (s_.emissive) {
      float w = 1;
      const int object = static_cast<int>(sp.id[i]) - 1;  // the ground (id 0) is not light-sampled
      if (depth > 0 && object >= 0 && !f_.emitterOfObject.empty() && f_.emitterOfObject[static_cast<size_t>(object)] >= 0) {
        const Emitter& em = f_.emitters[static_cast<size_t>(f_.emitterOfObject[static_cast<size_t>(object)])];
        const float cosE = std::abs(sp.gx[i] * d.x + sp.gy[i] * d.y + sp.gz[i] * d.z);
        w = weight(i, emitterPdf(em, sp.t[i] * sp.t[i], cosE));
      }
      float c[3] = {p.T[0][i] * sp.er[i] * w, p.T[1][i] * sp.eg[i] * w, p.T[2][i] * sp.eb[i] * w};
      add(i, c);
    }
  }
}

void PathTracer::lightSamples(const SurfacePacket& sp, int depth, std::uint32_t sample, Paths& p, float radiance[3][N]) {
  const LightSampling mode = s_.lightSampling;
  const bool indirect = depth >= 1;
  alignas(64) float contrib[3][N];
  RayPacket shadow;
  // Fills lane i's shadow ray towards wi (distance tfar) with T·f·cosθ·Li·w, unless
  // the BSDF or the ground plane says nothing comes from there.
  auto lane = [&](int i, V3 wi, float tfar, const float Li[3], float pl, float n) {
    const Bsdf& bsdf = p.bsdf[i];
    float fcos[3], pb;
    bsdf.eval(wi, fcos, pb);
    if (fcos[0] == 0 && fcos[1] == 0 && fcos[2] == 0) return;
    // Delta lights (pl = 0) and pure mirrors have no rival strategy.
    const float w = (!(pl > 0) || !(pb > 0) || mode == LightSampling::Light) ? 1.0f : powerHeuristic(n * pl, pb);
    float c[3];
    for (int ch = 0; ch < 3; ++ch) c[ch] = p.T[ch][i] * fcos[ch] * Li[ch] * w;
    clampIndirect(c, indirect, s_.clamp);
    if (!std::isfinite(c[0] + c[1] + c[2]) || !shadowLane(s_, sp, i, wi.x, wi.y, wi.z, tfar, shadow)) return;
    for (int ch = 0; ch < 3; ++ch) contrib[ch][i] = c[ch];
  };
  auto flush = [&]() { addUnblocked(*s_.accel, shadow, contrib, radiance, stats_); };

  for (size_t li = 0; li < s_.lights.size(); ++li) {
    const Light& l = s_.lights[li];
    const bool area = l.type == LightType::Area;
    if (area && mode == LightSampling::Bsdf) continue;  // found by the BSDF's rays alone
    const int n = area && depth == 0 ? l.samples : 1;
    for (int k = 0; k < n; ++k) {
      for (int i = 0; i < N; ++i) {
        shadow.setInactive(i);
        if (!p.alive[i]) continue;
        const V3 o{sp.ox[i], sp.oy[i], sp.oz[i]};
        if (l.type == LightType::Point) {
          const PointLightGeometry g = pointLightGeometry(l.position, sp.px[i], sp.py[i], sp.pz[i]);
          if (!(g.d2 > 0)) continue;
          const float e = g.invD * g.invD, Li[3] = {l.power.x * e, l.power.y * e, l.power.z * e};
          lane(i, {g.wix, g.wiy, g.wiz}, g.d2 * g.invD * (1 - 1e-4f), Li, 0, 1);
        } else if (l.type == LightType::Directional) {
          const float Li[3] = {l.power.x, l.power.y, l.power.z};
          lane(i, -1.0f * v3(l.direction), 1e30f, Li, 0, 1);
        } else {
          const sobol::Pad u = sobol::pad<2>(sample * static_cast<std::uint32_t>(n) + static_cast<std::uint32_t>(k),
                                          padSeed(p.key[i], kPadLight, depth, li));
          AreaSample a;
          if (!sampleArea(l, o, u.u[0], u.u[1], a)) continue;
          const float k1 = 1 / (a.pdf * static_cast<float>(n));
          const float Li[3] = {l.radiance.x * k1, l.radiance.y * k1, l.radiance.z * k1};
          lane(i, a.wi, a.distance * (1 - 1e-4f), Li, a.pdf, static_cast<float>(n));
        }
      }
      flush();
    }
  }

  if (mode == LightSampling::Bsdf) return;  // emitting objects and the sky: found by BSDF rays alone

  // Emitting objects: one of them by its power, a triangle by its area, a point on it.
  if (!f_.emitters.empty()) {
    for (int i = 0; i < N; ++i) {
      shadow.setInactive(i);
      if (!p.alive[i]) continue;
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
      if (!(dist > 0)) continue;
      const V3 wi = (1 / dist) * d;
      const float cosE = std::abs(dot(nrm, wi)) / std::sqrt(dot(nrm, nrm));
      if (!(cosE > 0)) continue;
      const float pl = emitterPdf(em, d2, cosE);
      const float Li[3] = {em.emission.x / pl, em.emission.y / pl, em.emission.z / pl};
      lane(i, wi, dist * (1 - 1e-4f), Li, pl, 1);
    }
    flush();
  }

  // The sky, sampled by its luminance over the half a point can see.
  for (int i = 0; i < N; ++i) {
    shadow.setInactive(i);
    if (!p.alive[i]) continue;
    const int side = sideOf(s_, sp, i);
    float up, low;
    envHalves(side, up, low);
    if (!(up + low > 0)) continue;
    const sobol::Pad u = sobol::pad<2>(sample, padSeed(p.key[i], kPadSky, depth));
    const float pUp = up / (up + low);
    float z;
    if (u.u[0] < pUp) {
      // z in [0, 1] with density ∝ a + c·z: the inverse of its quadratic CDF, in the
      // form that stays exact as c goes to 0.
      const float v = u.u[0] / pUp, K = envA_ + 0.5f * envC_;
      const float root = envA_ + std::sqrt(std::max(0.0f, envA_ * envA_ + 2 * envC_ * v * K));
      z = root > 0 ? std::min(1.0f, 2 * v * K / root) : 0.0f;
    } else {
      z = -(u.u[0] - pUp) / (1 - pUp);
    }
    const float r = std::sqrt(std::max(0.0f, 1 - z * z));
    const CosSin phi = cosSin2Pi(u.u[1]);
    const V3 wi{r * phi.c, r * phi.s, z};
    const float pl = envPdf(z, side);
    if (!(pl > 0)) continue;
    const glm::vec3 L = s_.background.at(z);
    const float Li[3] = {L.x / pl, L.y / pl, L.z / pl};
    lane(i, wi, 1e30f, Li, pl, 1);
  }
  flush();
}

bool PathTracer::scatter(const SurfacePacket& sp, int depth, std::uint32_t sample, Paths& p, RayPacket& next) const {
  bool any = false;
  for (int i = 0; i < N; ++i) {
    next.setInactive(i);
    if (!p.alive[i]) continue;
    const sobol::Pad u = sobol::pad(sample, padSeed(p.key[i], kPadBsdf, depth));
    V3 wi;
    float w[3], pdf;
    bool delta;
    if (!p.bsdf[i].sample(u.u[0], u.u[1], u.u[2], wi, w, pdf, delta)) {
      p.alive[i] = false;
      continue;
    }
    for (int c = 0; c < 3; ++c) p.T[c][i] *= w[c];
    // Russian roulette before a path's third vertex and on: it goes on with the chance
    // of its throughput's largest channel (when under 1), and is worth that much more.
    const float m = std::max(p.T[0][i], std::max(p.T[1][i], p.T[2][i]));
    if (depth >= 1 && m < 1) {
      if (!(u.u[3] < m)) {
        p.alive[i] = false;
        continue;
      }
      for (int c = 0; c < 3; ++c) p.T[c][i] /= m;
    }
    p.pdf[i] = pdf, p.delta[i] = delta;
    p.side[i] = sideOf(s_, sp, i);
    bounceLane(sp, i, wi.x, wi.y, wi.z, next);
    any = true;
  }
  return any;
}

}  // namespace spindle::SPINDLE_KERNEL_NS
