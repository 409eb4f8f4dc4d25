#include "trace/film.h"

#include <algorithm>
#include <bit>
#include <cstdint>

// Compiled once per instruction set (CMakeLists.txt); each build in its own namespace.
namespace spindle::SPINDLE_KERNEL_NS {

SPINDLE_HOT FilmBlock::FilmBlock(const TracerScene& s, const FrameData& f, const PixelBlock& pixels)
    : s_(s), f_(f), pixels_(pixels), adaptive_(s.noiseThreshold > 0), cryptomatte_(s.cryptomatteRanks > 0) {
  if (cryptomatte_)
    for (int k = 0; k < kCryptomatteKinds; ++k)
      for (int j = 0; j < 2; ++j)
        for (int i = 0; i < N; ++i) cryptoCount_[k][i] = 0, cryptoSurface_[k][j][i] = -1, cryptoCoverage_[k][j][i] = 0;
  for (int i = 0; i < N; ++i) {
    nearest_[i] = kInf;
    taken_[i] = 0;
    converged_[i] = pixels.pixel[i] < 0;
  }
  if (s.passes.has(Pass::Variance))
    for (int c = 0; c < 3; ++c)
      for (int i = 0; i < N; ++i) welfordMean_[c][i] = welfordM2_[c][i] = 0;
  if (s.passes.any())  // (read by addCameraHits and writeTo only where there are passes)
    for (const PassInfo& info : kPasses)
      for (int k = kPassOffsets[static_cast<size_t>(info.pass)]; k < kPassOffsets[static_cast<size_t>(info.pass) + 1]; ++k)
        for (int i = 0; i < N; ++i)
          pass_[k][i] = info.rule != PassRule::Nearest ? 0.0f : info.pass == Pass::Depth ? s.depthSky : info.none;
}

SPINDLE_HOT bool FilmBlock::done() const {
  if (!adaptive_) return false;
  bool all = true;
  for (int i = 0; i < N; ++i) all &= converged_[i];
  return all;
}

SPINDLE_HOT void FilmBlock::leaveOutDone(RayPacket& camera) const {
  if (pixels_.anyOutside || adaptive_)
    for (int i = 0; i < N; ++i)
      if (converged_[i]) camera.setInactive(i);  // past the right or bottom edge, or done
}

void FilmBlock::addSurfacePasses(const HitPacket& __restrict hits, const SurfacePacket& __restrict sp) {
  const glm::vec3 forward = f_.camForward;
  for (int i = 0; i < N; ++i) {
    if (!sp.hit[i]) continue;
    coverage_[i] += 1 - sp.pass[i];
    const float z = sp.t[i] * -(sp.wx[i] * forward.x + sp.wy[i] * forward.y + sp.wz[i] * forward.z);
    float value[4] = {};
    for (const PassInfo& info : kPasses) {
      if (info.rule != PassRule::Mean || !s_.passes.has(info.pass)) continue;
      produce(info.pass, hits, sp, i, z, value);
      for (int c = 0; c < info.components; ++c) pass_[kPassOffsets[static_cast<size_t>(info.pass)] + c][i] += value[c];
    }
    if (!(z < nearest_[i])) continue;
    nearest_[i] = z;
    for (const PassInfo& info : kPasses) {
      if (info.rule != PassRule::Nearest || !s_.passes.has(info.pass)) continue;
      produce(info.pass, hits, sp, i, z, value);
      for (int c = 0; c < info.components; ++c) pass_[kPassOffsets[static_cast<size_t>(info.pass)] + c][i] = value[c];
    }
  }
}

/// Each hit's coverage (its opacity, as the alpha counts it) to its object's and
/// material's ids.
void FilmBlock::addCryptomatte(const SurfacePacket& __restrict sp) {
  if (!s_.cryptomatteIds[0].empty()) addCryptomatteLayer<true>(0, sp);
  if (!s_.cryptomatteIds[1].empty()) addCryptomatteLayer<false>(1, sp);
}

template <bool kByObject>
void FilmBlock::addCryptomatteLayer(int k, const SurfacePacket& __restrict sp) {
  // Slots hold the surfaces' indices (the object's, or the material's), which the packet
  // has: their ids (hashes) are looked up once per pixel, in writeCryptomatte.
  std::int32_t(&__restrict surface0)[N] = cryptoSurface_[k][0];
  std::int32_t(&__restrict surface1)[N] = cryptoSurface_[k][1];
  float(&__restrict coverage0)[N] = cryptoCoverage_[k][0];
  float(&__restrict coverage1)[N] = cryptoCoverage_[k][1];
  std::int32_t(&__restrict count)[N] = cryptoCount_[k];
  alignas(64) std::int32_t surface[N], rest[N];
  // (A lane that hit nothing reads object 0 or material 0: it is not counted.)
  for (int i = 0; i < N; ++i) surface[i] = kByObject ? static_cast<std::int32_t>(sp.id[i]) : sp.material[i];
  // The common cases in one vector loop: a pixel's first or second surface (inside a
  // surface, and on the edge between two), seen again or for the first time.
  std::int32_t others = 0;
  for (int i = 0; i < N; ++i) {
    const float w = 1 - sp.pass[i];
    const std::int32_t empty0 = static_cast<std::int32_t>(count[i] == 0) & sp.hit[i];
    const std::int32_t in0 = (static_cast<std::int32_t>(surface0[i] == surface[i]) & sp.hit[i]) | empty0;
    surface0[i] = empty0 ? surface[i] : surface0[i];
    count[i] = empty0 ? 1 : count[i];
    coverage0[i] += in0 ? w : 0.0f;
    const std::int32_t notIn0 = sp.hit[i] & (in0 ^ 1);
    const std::int32_t empty1 = notIn0 & static_cast<std::int32_t>(count[i] == 1);
    const std::int32_t in1 = (notIn0 & static_cast<std::int32_t>(surface1[i] == surface[i]) & static_cast<std::int32_t>(count[i] >= 2)) | empty1;
    surface1[i] = empty1 ? surface[i] : surface1[i];
    count[i] = empty1 ? 2 : count[i];
    coverage1[i] += in1 ? w : 0.0f;
    rest[i] = notIn0 & (in1 ^ 1);
    others |= rest[i];
  }
  if (!others) return;
  // The rest (a pixel's third surface and on, where three meet) lane by lane.
  static_assert(N <= 64);
  std::uint64_t lanes = 0;
  for (int i = 0; i < N; ++i) lanes |= static_cast<std::uint64_t>(rest[i]) << i;
  for (; lanes; lanes &= lanes - 1) {
    const int i = std::countr_zero(lanes);
    std::int32_t& n = count[i];
    int j = 2;
    while (j < n && cryptoSurface_[k][j][i] != surface[i]) ++j;
    if (j < n) cryptoCoverage_[k][j][i] += 1 - sp.pass[i];
    else if (j < kCryptomatteSlots) cryptoSurface_[k][j][i] = surface[i], cryptoCoverage_[k][j][i] = 1 - sp.pass[i], n = j + 1;
  }
}

/// Lane i's ranks into pixel p of each layer: ids by decreasing coverage (ties: the
/// smaller id's bits first, so the order never depends on the samples' order), coverage
/// as a fraction of the pixel's samples. Past the ids it saw the ranks keep their zeros
/// (a rank's plane is made when a pixel first reaches it: cryptomatte_planes.h).
void FilmBlock::writeCryptomatte(Framebuffer& fb, int i, size_t p, float inv) const {
  for (int k = 0; k < kCryptomatteKinds; ++k) {
    CryptomattePlanes& planes = fb.cryptomatte[static_cast<size_t>(k)];
    if (planes.empty()) continue;
    const std::uint32_t* ids = s_.cryptomatteIds[static_cast<size_t>(k)].data();
    if (cryptoCount_[k][i] == 1) {  // inside a surface: most pixels
      if (!(cryptoCoverage_[k][0][i] > 0)) continue;  // a fully cut-out surface covers nothing: no id
      float* out = planes.rank(0) + 2 * p;
      out[0] = std::bit_cast<float>(ids[cryptoSurface_[k][0][i]]);
      out[1] = cryptoCoverage_[k][0][i] * inv;
      continue;
    }
    // The surfaces' ids; surfaces of one name (one id) count as one.
    std::uint32_t id[kCryptomatteSlots];
    float coverage[kCryptomatteSlots];
    int n = 0;
    for (int j = 0; j < cryptoCount_[k][i]; ++j) {
      if (!(cryptoCoverage_[k][j][i] > 0)) continue;  // seen only where fully cut out: no id
      const std::uint32_t h = ids[cryptoSurface_[k][j][i]];
      int m = 0;
      while (m < n && id[m] != h) ++m;
      if (m < n) coverage[m] += cryptoCoverage_[k][j][i];
      else id[n] = h, coverage[n++] = cryptoCoverage_[k][j][i];
    }
    // Insertion sort: n is 1 or 2 but where three surfaces meet in a pixel (std::sort's
    // set-up cost more than the sorting: a stalled store per pixel).
    int order[kCryptomatteSlots];
    for (int j = 0; j < n; ++j) {
      int m = j;
      for (; m > 0; --m) {
        const int o = order[m - 1];
        if (!(coverage[j] > coverage[o] || (coverage[j] == coverage[o] && id[j] < id[o]))) break;
        order[m] = o;
      }
      order[m] = j;
    }
    const int ranks = std::min(n, planes.ranks());
    for (int r = 0; r < ranks; ++r) {
      float* out = planes.rank(r) + 2 * p;
      out[0] = std::bit_cast<float>(id[order[r]]);
      out[1] = coverage[order[r]] * inv;
    }
  }
}

void FilmBlock::produce(Pass p, const HitPacket& hits, const SurfacePacket& sp, int i, float z, float* out) const {
  switch (p) {
    case Pass::Depth: out[0] = z; return;
    case Pass::Normal: out[0] = sp.nx[i], out[1] = sp.ny[i], out[2] = sp.nz[i]; return;
    case Pass::Albedo: out[0] = albedoOf(sp, 0, i), out[1] = albedoOf(sp, 1, i), out[2] = albedoOf(sp, 2, i); return;
    case Pass::Id: out[0] = sp.id[i]; return;
    case Pass::Motion: screenMotion(hits, sp, i, f_.objectNext, f_.ndcNext, out[0], out[1]); return;
    case Pass::Samples: return;   // counted, not produced
    case Pass::Variance: return;  // from the samples' radiance (addSample)
    case Pass::Vectors:
      screenMotion(hits, sp, i, f_.objectNext, f_.ndcNext, out[0], out[1]);
      screenMotion(hits, sp, i, f_.objectPrevious, f_.ndcPrevious, out[2], out[3]);
      return;
  }
}

/// Where lane i's surface point is on screen at this frame's time and at the other
/// frame's, the difference in pixels (+u right, +v up); 0 where either is behind the camera.
void FilmBlock::screenMotion(const HitPacket& hits, const SurfacePacket& sp, int i, const std::vector<Mat4>& objectThen,
                             const Mat4& ndcThen, float& u, float& v) const {
  float now[4] = {sp.px[i], sp.py[i], sp.pz[i], 1}, next[4] = {now[0], now[1], now[2], 1};  // the ground stays put
  if (sp.id[i] != 0) {
    // The hit on the object's own mesh, carried by its transforms at both frames.
    const FrameInstance& fi = f_.instances[hits.instance[i]];
    const glm::uvec3 t = fi.mesh->triangles[hits.prim[i]];
    const float bu = hits.u[i], bv = hits.v[i], bw = 1 - bu - bv;
    const glm::vec3 &p0 = fi.mesh->positions[t.x], &p1 = fi.mesh->positions[t.y], &p2 = fi.mesh->positions[t.z];
    const float px = bw * p0.x + bu * p1.x + bv * p2.x, py = bw * p0.y + bu * p1.y + bv * p2.y, pz = bw * p0.z + bu * p1.z + bv * p2.z;
    transformPoint(f_.objectNow[static_cast<size_t>(fi.object)], px, py, pz, now);
    transformPoint(objectThen[static_cast<size_t>(fi.object)], px, py, pz, next);
  }
  float a[4], b[4];
  transformPoint(f_.ndcNow, now[0], now[1], now[2], a);
  transformPoint(ndcThen, next[0], next[1], next[2], b);
  const bool ok = a[3] > 0 && b[3] > 0;
  u = ok ? (b[0] / b[3] - a[0] / a[3]) * static_cast<float>(s_.width) : 0.0f;
  v = ok ? (a[1] / a[3] - b[1] / b[3]) * static_cast<float>(s_.height) : 0.0f;
}

SPINDLE_HOT void FilmBlock::addSample(int sample, const float (*__restrict radiance)[N]) {
  for (int i = 0; i < N; ++i) {
    r_[i] += radiance[0][i];
    g_[i] += radiance[1][i];
    b_[i] += radiance[2][i];
  }
  if (s_.passes.has(Pass::Variance)) {
    // Welford's running mean and sum of squared deviations, per channel: the plain
    // Σx² − (Σx)²/n cancels to 0 (or less) for a pixel whose samples differ by little,
    // such as a sky's gradient, whose variance the z-test must not take for none.
    // (A pixel that stopped under adaptive sampling takes no sample: it is left out.)
    alignas(64) float weight[N];  // 1 / the pixel's samples so far; 0 for one that took none
    for (int i = 0; i < N; ++i) {
      const bool takes = !adaptive_ || !converged_[i];
      weight[i] = takes ? 1.0f / static_cast<float>(adaptive_ ? taken_[i] + 1 : sample + 1) : 0.0f;
    }
    for (int c = 0; c < 3; ++c) {
      float* __restrict mean = welfordMean_[c];
      float* __restrict m2 = welfordM2_[c];
      const float* __restrict x = radiance[c];
      for (int i = 0; i < N; ++i) {
        const float delta = x[i] - mean[i];
        const float updated = mean[i] + delta * weight[i];
        m2[i] += weight[i] > 0 ? delta * (x[i] - updated) : 0.0f;
        mean[i] = updated;
      }
    }
  }
  if (!adaptive_) return;
  // A pixel stops taking samples once its error estimate is under the threshold (Cycles'
  // estimate: the mean of all samples against twice the mean of the odd ones), checked
  // every 4 samples from min_samples on.
  const int n = sample + 1;
  for (int i = 0; i < N; ++i) {
    if (converged_[i]) continue;
    taken_[i] = n;
    if (sample & 1) oddR_[i] += radiance[0][i], oddG_[i] += radiance[1][i], oddB_[i] += radiance[2][i];
    if (n < s_.minSamples || n % 4 != 0) continue;
    const float invN = 1.0f / static_cast<float>(n);
    const float difference = (std::abs(r_[i] - 2 * oddR_[i]) + std::abs(g_[i] - 2 * oddG_[i]) + std::abs(b_[i] - 2 * oddB_[i])) * invN;
    const float scale = std::sqrt(std::max(0.0f, r_[i] + g_[i] + b_[i]) * invN);
    converged_[i] = difference / (0.0001f + scale) < s_.noiseThreshold;
  }
}

SPINDLE_HOT void FilmBlock::writeTo(Framebuffer& fb) const {
  // The colour, in a loop without calls; then, where the frame has them, Cryptomatte and
  // the passes.
  const bool transparent = s_.transparentFilm;
  for (int i = 0; i < N; ++i) {
    if (pixels_.pixel[i] < 0) continue;
    const float inv = 1.0f / static_cast<float>(adaptive_ ? taken_[i] : s_.samples);
    float* out = fb.rgba.data() + 4 * static_cast<size_t>(pixels_.pixel[i]);
    out[0] = r_[i] * inv, out[1] = g_[i] * inv, out[2] = b_[i] * inv, out[3] = transparent ? coverage_[i] * inv : 1.0f;
  }
  if (!cryptomatte_ && !s_.passes.any()) return;  // (most frames)
  for (int i = 0; i < N; ++i) {
    if (pixels_.pixel[i] < 0) continue;
    const int samples = adaptive_ ? taken_[i] : s_.samples;
    const float inv = 1.0f / static_cast<float>(samples);
    const size_t p = static_cast<size_t>(pixels_.pixel[i]);
    if (cryptomatte_) writeCryptomatte(fb, i, p, inv);
    if (!s_.passes.any()) continue;
    for (const PassInfo& info : kPasses) {
      PixelPlane& plane = fb.pass(info.pass);
      if (plane.empty()) continue;
      const int first = kPassOffsets[static_cast<size_t>(info.pass)];
      if (info.rule == PassRule::Variance) {  // of the mean: the samples' variance / n
        for (int c = 0; c < 3; ++c)
          plane[3 * p + static_cast<size_t>(c)] =
              samples < 2 ? kInf : welfordM2_[c][i] / (static_cast<float>(samples) * static_cast<float>(samples - 1));
        continue;
      }
      for (int c = 0; c < info.components; ++c) {
        const float value = info.rule == PassRule::Count  ? static_cast<float>(samples)
                            : info.rule == PassRule::Mean ? pass_[first + c][i] * inv
                                                          : pass_[first + c][i];
        plane[static_cast<size_t>(info.components) * p + static_cast<size_t>(c)] = value;
      }
    }
  }
}

}  // namespace spindle::SPINDLE_KERNEL_NS
