#pragma once
// A texture as the kernels filter it: its image (read by OpenImageIO through the image
// module, any format it reads), linear, as a mip pyramid in memory (each level a 2x2 box
// filter of the one above), made once per Renderer (makeTextureImage); and the lane
// functions that look it up: trilinear (bilinear in the two levels around the pixel's
// footprint, blended), in plain float arithmetic, so the same bits on every CPU.
//
// Spindle filters its textures itself rather than through OpenImageIO's TextureSystem:
// the TextureSystem's lookups, point by point (its 2.4 batched call mixed lanes up),
// cost about 0.3 µs each, 29 times the benchmark frame's time for colour, roughness and
// normal maps (docs/performance.md, "Textures").
#include <cstdint>
#include <vector>

#include "trace/lane_math.h"
#include "spindle/scene/scene.h"

namespace spindle {

struct TextureLevel {
  int width = 0, height = 0;
  size_t offset = 0;  // of its first texel in TextureImage::texels
};

struct TextureImage {
  int channels = 1;  // 1 or 3
  std::vector<TextureLevel> levels;  // level 0 the image itself, the last 1x1
  std::vector<float> texels;         // every level, rows from the top, channels interleaved
  glm::vec3 mean{0};                 // the last level's texel (grey: its one channel thrice)
  size_t bytes() const { return texels.size() * sizeof(float); }
};

/// The pyramid of an image of width × height pixels of `channels` (1 or 3) floats, rows
/// from the top (`texels` reserved for pyramidFloats, it grows in place).
TextureImage makeTextureImage(int width, int height, int channels, std::vector<float> texels);
/// The floats of the whole pyramid of such an image.
size_t pyramidFloats(int width, int height, int channels);

}  // namespace spindle

namespace spindle::SPINDLE_KERNEL_NS {

/// log2 x for x > 0, to about 0.005 (the level of detail: a blend weight), from the
/// float's exponent and a quadratic in its mantissa; plain arithmetic.
SPINDLE_LANE float log2Rough(float x) {
  const std::uint32_t bits = std::bit_cast<std::uint32_t>(x);
  const float e = static_cast<float>(static_cast<int>((bits >> 23) & 255u) - 127);
  const float m = std::bit_cast<float>((bits & 0x007fffffu) | 0x3f800000u) - 1;  // [0, 1)
  return e + m * (1.3465557f - 0.3465557f * m);
}

/// A coordinate brought into the image's range as `kWrap` reads it: periodic into [0, 1),
/// mirror into [0, 1] (reflected every other repeat); clamp and black as they are.
template <TextureWrap kWrap>
SPINDLE_LANE float wrapCoordinate(float s) {
  if constexpr (kWrap == TextureWrap::Periodic) {
    return s - std::floor(s);
  } else if constexpr (kWrap == TextureWrap::Mirror) {
    const float r = s - 2 * std::floor(0.5f * s);  // [0, 2)
    return r < 1 ? r : 2 - r;
  } else {
    return s;
  }
}

/// The texel index i (from a wrapped coordinate: -1 to n) in a row or column of n under
/// `kWrap`, without a division; -1 where `black` leaves it out.
template <TextureWrap kWrap>
SPINDLE_LANE int wrapTexel(int i, int n) {
  if constexpr (kWrap == TextureWrap::Periodic) {
    return i < 0 ? i + n : i >= n ? i - n : i;
  } else if constexpr (kWrap == TextureWrap::Black) {
    return ((i < 0) | (i >= n)) ? -1 : i;
  } else {  // clamp; mirror (its coordinate already in [0, 1]: the edge texel twice)
    return std::min(std::max(i, 0), n - 1);
  }
}

/// A texture's levels as the lane loops read them: 32-bit sizes and offsets in small
/// arrays (a lane's level is an index into them), the texels' base pointer.
struct TextureLevels {
  static constexpr int kMax = 32;  // (a 2^31-texel side has 32 levels)
  int width[kMax], height[kMax], offset[kMax];
  float fw[kMax], fh[kMax];
  int last, channels;
  const float* texels;
};
SPINDLE_LANE TextureLevels textureLevels(const TextureImage& img) {
  TextureLevels t{};
  t.last = std::min(static_cast<int>(img.levels.size()), TextureLevels::kMax) - 1;
  t.channels = img.channels;
  t.texels = img.texels.data();
  for (int l = 0; l <= t.last; ++l) {
    const TextureLevel& v = img.levels[static_cast<size_t>(l)];
    t.width[l] = v.width, t.height[l] = v.height, t.offset[l] = static_cast<int>(v.offset);
    t.fw[l] = static_cast<float>(v.width), t.fh[l] = static_cast<float>(v.height);
  }
  return t;
}

/// Bilinear lookups of a packet's lanes, each at its own level (level[i]) and (s, t)
/// ((0, 0) the image's top-left corner), into out[channel][lane]; kDerivatives: the first
/// channel's derivatives in s and t too. Separate straight loops (the texels' indices,
/// then one gather per corner and channel), so that they vectorise.
template <TextureWrap kWrap, int kChannels, bool kDerivatives>
SPINDLE_LANE void bilinearLanes(const TextureLevels& T, const std::int32_t* level, const float* s, const float* t, float (*out)[N],
                                float* dds, float* ddt) {
  alignas(64) std::int32_t corner[4][N];
  alignas(64) float ax[N], ay[N], keep[4][N], fw[N], fh[N];
  for (int i = 0; i < N; ++i) {
    const int l = level[i], W = T.width[l], H = T.height[l];
    fw[i] = T.fw[l], fh[i] = T.fh[l];
    const float x = wrapCoordinate<kWrap>(s[i]) * fw[i] - 0.5f, y = wrapCoordinate<kWrap>(t[i]) * fh[i] - 0.5f;
    const float fx0 = std::floor(x), fy0 = std::floor(y);
    ax[i] = x - fx0, ay[i] = y - fy0;
    // (A coordinate far beyond the image, or a NaN: held where an int converts.)
    const int x0 = static_cast<int>(std::min(std::max(fx0, -1e8f), 1e8f)), y0 = static_cast<int>(std::min(std::max(fy0, -1e8f), 1e8f));
    const int xa = wrapTexel<kWrap>(x0, W), xb = wrapTexel<kWrap>(x0 + 1, W);
    const int ya = wrapTexel<kWrap>(y0, H), yb = wrapTexel<kWrap>(y0 + 1, H);
    const int xs[4] = {xa, xb, xa, xb}, ys[4] = {ya, ya, yb, yb};
    for (int c = 0; c < 4; ++c) {
      const bool none = (xs[c] < 0) | (ys[c] < 0);  // (black's texels beyond the edge)
      keep[c][i] = none ? 0.0f : 1.0f;
      corner[c][i] = T.offset[l] + (std::max(ys[c], 0) * W + std::max(xs[c], 0)) * kChannels;
    }
  }
  for (int k = 0; k < kChannels; ++k)
    for (int i = 0; i < N; ++i) {
      const float p00 = keep[0][i] * T.texels[corner[0][i] + k], p10 = keep[1][i] * T.texels[corner[1][i] + k];
      const float p01 = keep[2][i] * T.texels[corner[2][i] + k], p11 = keep[3][i] * T.texels[corner[3][i] + k];
      const float top = p00 + ax[i] * (p10 - p00), bottom = p01 + ax[i] * (p11 - p01);
      out[k][i] = top + ay[i] * (bottom - top);
      if (kDerivatives && k == 0) {
        dds[i] = ((p10 - p00) + ay[i] * ((p11 - p01) - (p10 - p00))) * fw[i];
        ddt[i] = (bottom - top) * fh[i];
      }
    }
}

/// Trilinear lookups of a packet's lanes at (s, t) whose footprints across a pixel are
/// (dsdx, dtdx) and (dsdy, dtdy): the level where the footprint's longer axis is one
/// texel and the next, blended. out: 3 channels (a one-channel image's thrice);
/// kDerivatives: dds, ddt.
template <TextureWrap kWrap, int kChannels, bool kDerivatives>
SPINDLE_LANE void trilinearLanes(const TextureLevels& T, const float* s, const float* t, const float* dsdx, const float* dtdx, const float* dsdy,
                                 const float* dtdy, float (*out)[N], float* dds, float* ddt) {
  alignas(64) std::int32_t l0[N], l1[N];
  alignas(64) float f[N];
  std::int32_t blend = 0;
  for (int i = 0; i < N; ++i) {
    // The footprint's axes in texels of level 0; the longer one picks the level.
    const float ax = dsdx[i] * T.fw[0], ay = dtdx[i] * T.fh[0], bx = dsdy[i] * T.fw[0], by = dtdy[i] * T.fh[0];
    const float texels = std::sqrt(std::max(ax * ax + ay * ay, bx * bx + by * by));
    float lod = texels > 1 ? log2Rough(texels) : 0.0f;
    lod = std::min(lod, static_cast<float>(T.last));  // (a NaN: level 0)
    l0[i] = static_cast<std::int32_t>(lod > 0 ? lod : 0.0f);
    l1[i] = std::min(l0[i] + 1, T.last);
    f[i] = lod > 0 ? lod - static_cast<float>(l0[i]) : 0.0f;
    blend |= f[i] > 0;
  }
  alignas(64) float a[kChannels][N], da[N], ta[N];
  bilinearLanes<kWrap, kChannels, kDerivatives>(T, l0, s, t, a, da, ta);
  for (int c = 0; c < 3; ++c)
    for (int i = 0; i < N; ++i) out[c][i] = a[kChannels == 3 ? c : 0][i];
  if (kDerivatives)
    for (int i = 0; i < N; ++i) dds[i] = da[i], ddt[i] = ta[i];
  if (!blend) return;  // (every lane magnified, or at the last level: the blend would give the same values)
  alignas(64) float b[kChannels][N], db[N], tb[N];
  bilinearLanes<kWrap, kChannels, kDerivatives>(T, l1, s, t, b, db, tb);
  for (int c = 0; c < 3; ++c)
    for (int i = 0; i < N; ++i) out[c][i] = out[c][i] + f[i] * (b[kChannels == 3 ? c : 0][i] - out[c][i]);
  if (kDerivatives)
    for (int i = 0; i < N; ++i) dds[i] = da[i] + f[i] * (db[i] - da[i]), ddt[i] = ta[i] + f[i] * (tb[i] - ta[i]);
}

}  // namespace spindle::SPINDLE_KERNEL_NS
