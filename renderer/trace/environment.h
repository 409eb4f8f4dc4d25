#pragma once
// The environment light: a lat-long (equirectangular) map of the radiance from far away,
// z up (docs/conventions.md, "Environment maps"), seen by the camera (its pixels
// interpolated bilinearly) and lighting the scene as its pixels, sampled by luminance: a
// piecewise-constant distribution over the pixels weighted by the solid angle each
// covers (pbrt-v4's image infinite light).
// Made once per Renderer (makeEnvironmentMap); the lane functions are the one definition
// of its radiance, density and sampling, for both integrators and the tests.
#include <cstdint>
#include <string>
#include <vector>

#include "trace/lane_math.h"
#include "trace/lights.h"
#include "spindle/scene/scene.h"

namespace spindle {

struct EnvironmentMap {
  int width = 0, height = 0;
  std::vector<float> rgb;      // per pixel from the top row: the map × intensity (negative values 0)
  std::vector<float> rowCdf;   // height + 1: the chance of the rows above each row's top edge
  std::vector<float> colCdf;   // height × (width + 1): within each row, the columns'
  std::vector<float> density;  // per pixel: its chance × width × height (the density over the unit square of (u, v))
  float rotation = 0;          // radians about +z
  float meanLuminance = 0;     // over the sphere, by solid angle: the path integrator's estimate
  bool sampled = false;        // some pixel has light
};

/// The map of `rgb` (width × height pixels of 3 floats, top row first) × `intensity`,
/// turned by `rotationDegrees`; its distribution. Throws RenderError on a map of no pixels.
EnvironmentMap makeEnvironmentMap(int width, int height, std::vector<float> rgb, float intensity, float rotationDegrees);

/// scene.environment's map, read through the image module (OpenImageIO): R, G, B by name
/// where the file names them so, else its first three channels (or its one, grey).
/// Throws SceneError at the file's key when it cannot be read or has 2 channels.
EnvironmentMap readEnvironmentMap(const SceneDesc& scene);

}  // namespace spindle

namespace spindle::SPINDLE_KERNEL_NS {

/// The radiance at (u, v) of the map (u from its left edge, v from its top), by bilinear
/// interpolation between its pixels' centres: periodic across the left and right edges,
/// held at the poles.
inline glm::vec3 environmentAt(const EnvironmentMap& m, float u, float v) {
  const float fx = u * static_cast<float>(m.width) - 0.5f, fy = v * static_cast<float>(m.height) - 0.5f;
  const float x0f = std::floor(fx), y0f = std::floor(fy);
  const float ax = fx - x0f, ay = fy - y0f;
  int x0 = static_cast<int>(x0f) % m.width;
  x0 = x0 < 0 ? x0 + m.width : x0;
  const int x1 = x0 + 1 == m.width ? 0 : x0 + 1;
  const int y0 = std::min(m.height - 1, std::max(0, static_cast<int>(y0f))), y1 = std::min(m.height - 1, std::max(0, static_cast<int>(y0f) + 1));
  const size_t w = static_cast<size_t>(m.width);
  const float *a = &m.rgb[3 * (static_cast<size_t>(y0) * w + static_cast<size_t>(x0))], *b = &m.rgb[3 * (static_cast<size_t>(y0) * w + static_cast<size_t>(x1))];
  const float *c = &m.rgb[3 * (static_cast<size_t>(y1) * w + static_cast<size_t>(x0))], *d = &m.rgb[3 * (static_cast<size_t>(y1) * w + static_cast<size_t>(x1))];
  float out[3];
  for (int k = 0; k < 3; ++k) {
    const float top = a[k] + ax * (b[k] - a[k]), bottom = c[k] + ax * (d[k] - c[k]);
    out[k] = top + ay * (bottom - top);
  }
  return {out[0], out[1], out[2]};
}

/// (u, v) on the map of a unit direction.
inline void environmentUv(const EnvironmentMap& m, float dx, float dy, float dz, float& u, float& v) {
  // Longitude about +z from +x towards +y, less the map's rotation; the map's centre
  // column faces longitude 0, its left edge +180°: u = 0.5 - longitude / 2π.
  // (In plain float arithmetic: libm's last bits depend on the CPU.)
  u = 0.5f - (atan2Plain(dy, dx) - m.rotation) * (1 / kTwoPiF);
  u -= std::floor(u);
  v = acosPlain(std::min(1.0f, std::max(-1.0f, dz))) * kInvPiF;
}

/// The pixel a unit direction falls in: its column x and row y (y = 0 the top row): the
/// cell of the sampling distribution.
struct EnvironmentPixel {
  int x, y;
};
inline EnvironmentPixel environmentPixel(const EnvironmentMap& m, float dx, float dy, float dz) {
  float u, v;
  environmentUv(m, dx, dy, dz, u, v);
  const int x = std::min(m.width - 1, std::max(0, static_cast<int>(u * static_cast<float>(m.width))));
  const int y = std::min(m.height - 1, std::max(0, static_cast<int>(v * static_cast<float>(m.height))));
  return {x, y};
}

/// The radiance from a unit direction as it lights a surface: the pixel it falls in (the
/// distribution's own piecewise-constant function, so that light sampling draws exactly
/// what it lights by, and a small bright patch lights without noise).
inline glm::vec3 environmentRadiance(const EnvironmentMap& m, float dx, float dy, float dz) {
  const EnvironmentPixel p = environmentPixel(m, dx, dy, dz);
  const float* c = &m.rgb[3 * (static_cast<size_t>(p.y) * static_cast<size_t>(m.width) + static_cast<size_t>(p.x))];
  return {c[0], c[1], c[2]};
}

/// The radiance from a unit direction as the camera sees it, directly or in mirrors and
/// through glass (a chain of delta lobes): interpolated between the pixels' centres, so
/// that a map of a few hundred pixels across is no mosaic behind the scene.
inline glm::vec3 environmentSeen(const EnvironmentMap& m, float dx, float dy, float dz) {
  float u, v;
  environmentUv(m, dx, dy, dz, u, v);
  return environmentAt(m, u, v);
}

/// The density (solid angle) with which environmentSample picks a unit direction.
inline float environmentPdf(const EnvironmentMap& m, float dx, float dy, float dz) {
  if (!m.sampled) return 0;
  const EnvironmentPixel p = environmentPixel(m, dx, dy, dz);
  const float sinTheta = std::sqrt(std::max(0.0f, 1 - dz * dz));
  const float d = m.density[static_cast<size_t>(p.y) * static_cast<size_t>(m.width) + static_cast<size_t>(p.x)];
  return sinTheta > 0 ? d / (2 * kPiF * kPiF * sinTheta) : 0.0f;
}

/// Index of the interval of the CDF cdf[0..n] (cdf[0] = 0, cdf[n] = 1) that holds u, and
/// where in it (0 to 1).
inline int cdfInterval(const float* cdf, int n, float u, float& within) {
  int lo = 0, hi = n;  // cdf[lo] <= u < cdf[hi]
  while (hi - lo > 1) {
    const int mid = (lo + hi) / 2;
    if (cdf[mid] <= u) lo = mid;
    else hi = mid;
  }
  const float width = cdf[lo + 1] - cdf[lo];
  within = width > 0 ? std::min(0x1.fffffep-1f, (u - cdf[lo]) / width) : 0.5f;
  return lo;
}

/// A direction by the map's luminance from (u0, u1) in [0, 1)²: a row by u1, a column in
/// it by u0, a point within the pixel.
inline LightSample environmentSample(const EnvironmentMap& m, float u0, float u1) {
  const LightSample none{false, {0, 0, 1}, 0, {0, 0, 0}, 0};
  if (!m.sampled) return none;
  float fy, fx;
  const int y = cdfInterval(m.rowCdf.data(), m.height, u1, fy);
  const int x = cdfInterval(&m.colCdf[static_cast<size_t>(y) * static_cast<size_t>(m.width + 1)], m.width, u0, fx);
  const float u = (static_cast<float>(x) + fx) / static_cast<float>(m.width);
  const float v = (static_cast<float>(y) + fy) / static_cast<float>(m.height);
  // θ = v·π, φ = (0.5 - u)·2π + rotation, as fractions of a turn for cosSin2Pi.
  float turn = (0.5f - u) + m.rotation * (1 / kTwoPiF);
  turn -= std::floor(turn);
  const CosSin phi = cosSin2Pi(turn), theta = cosSin2Pi(0.5f * v);
  const float sinTheta = theta.s;
  const V3 wi{sinTheta * phi.c, sinTheta * phi.s, theta.c};
  const size_t at = static_cast<size_t>(y) * static_cast<size_t>(m.width) + static_cast<size_t>(x);
  const float pdf = sinTheta > 0 ? m.density[at] / (2 * kPiF * kPiF * sinTheta) : 0.0f;
  if (!(pdf > 0)) return none;
  const float* c = &m.rgb[3 * at];
  return {true, wi, 1e30f, {c[0] / pdf, c[1] / pdf, c[2] / pdf}, pdf};
}

}  // namespace spindle::SPINDLE_KERNEL_NS
