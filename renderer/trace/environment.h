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
  // Walker's alias table over the pixels by luminance × solid angle: slot k of
  // width × height is picked with chance 1/n and keeps pixel k with chance keep[k], else
  // gives alias[k] (O(1) per sample: a binary search over the rows and columns cost
  // the path integrator 30% of a frame).
  std::vector<float> keep;
  std::vector<std::uint32_t> alias;
  std::vector<float> density;  // per pixel: its chance × width × height (the density over the unit square of (u, v))
  float rotation = 0;          // radians about +z
  double invWidth = 1;         // 1 / width
  float meanLuminance = 0;     // over the sphere, by solid angle: the path integrator's estimate
  bool sampled = false;        // some pixel has light
};

/// The map of `rgb` (width × height pixels of 3 floats, top row first) × `intensity`,
/// turned by `rotationDegrees`; its distribution. Throws RenderError on a map of no pixels.
EnvironmentMap makeEnvironmentMap(int width, int height, std::vector<float> rgb, float intensity, float rotationDegrees);

/// scene.environment's map, read through the image module (OpenImageIO): R, G, B by name
/// where the file names them so, else its first three channels (or its one, grey).
/// Throws SceneError at the file's key when it cannot be read or has 2 channels. `frame`
/// picks an animated map's file (its frame token); a still map reads the same at any.
EnvironmentMap readEnvironmentMap(const SceneDesc& scene, int frame);

}  // namespace spindle

namespace spindle::SPINDLE_KERNEL_NS {

/// The radiance at (u, v) of the map (u from its left edge, v from its top), by bilinear
/// interpolation between its pixels' centres: periodic across the left and right edges,
/// held at the poles.
SPINDLE_LANE glm::vec3 environmentAt(const EnvironmentMap& m, float u, float v) {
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
SPINDLE_LANE void environmentUv(const EnvironmentMap& m, float dx, float dy, float dz, float& u, float& v) {
  // Longitude about +z from +x towards +y, less the map's rotation; the map's centre
  // column faces longitude 0, its left edge +180°: u = 0.5 - longitude / 2π.
  // (In plain float arithmetic: libm's last bits depend on the CPU.)
  u = 0.5f - (atan2Plain(dy, dx) - m.rotation) * (1 / kTwoPiF);
  u -= std::floor(u);
  v = acosPlain(std::min(1.0f, std::max(-1.0f, dz))) * kInvPiF;
}

/// A direction by the map's luminance from (u0, u1) in [0, 1)²: a pixel by u0 (the alias
/// table's slot and coin), a point within it by u1 (its high bits across, its low bits
/// down).
/// The pixel environmentSample draws by u0 (a map with light: m.sampled).
SPINDLE_LANE int environmentPixel(const EnvironmentMap& m, float u0) {
  const int n = static_cast<int>(m.keep.size());
  const float slot = u0 * static_cast<float>(n);
  const int k = std::min(n - 1, static_cast<int>(slot));
  return slot - static_cast<float>(k) < m.keep[static_cast<size_t>(k)] ? k : static_cast<int>(m.alias[static_cast<size_t>(k)]);
}

/// environmentSample's direction within pixel `at`, whose density and radiance are
/// m.density[at] and m.rgb[3 at ...] (given: a lane loop gathers them first, so that
/// this arithmetic vectorises).
SPINDLE_LANE LightSample environmentSampleIn(const EnvironmentMap& m, int at, float density, float r, float g, float b, float u1) {
  // Its column and row, without an integer division (exact in double far beyond any map).
  const int y = static_cast<int>((static_cast<double>(at) + 0.5) * m.invWidth), x = at - y * m.width;
  const float fx = u1, fy = u1 * 4096.0f - std::floor(u1 * 4096.0f);
  const float u = (static_cast<float>(x) + fx) / static_cast<float>(m.width);
  const float v = (static_cast<float>(y) + fy) / static_cast<float>(m.height);
  // θ = v·π, φ = (0.5 - u)·2π + rotation, as fractions of a turn for cosSin2Pi.
  float turn = (0.5f - u) + m.rotation * (1 / kTwoPiF);
  turn -= std::floor(turn);
  const CosSin phi = cosSin2Pi(turn), theta = cosSin2Pi(0.5f * v);
  const float sinTheta = theta.s;
  const V3 wi{sinTheta * phi.c, sinTheta * phi.s, theta.c};
  const float pdf = sinTheta > 0 ? density / (2 * kPiF * kPiF * sinTheta) : 0.0f;
  const bool ok = pdf > 0;
  const float inv = ok ? 1 / pdf : 0.0f;
  return {ok, wi, 1e30f, {r * inv, g * inv, b * inv}, pdf};
}

SPINDLE_LANE LightSample environmentSample(const EnvironmentMap& m, float u0, float u1) {
  if (!m.sampled) return {false, {0, 0, 1}, 0, {0, 0, 0}, 0};
  const int at = environmentPixel(m, u0);
  const float* c = &m.rgb[3 * static_cast<size_t>(at)];
  return environmentSampleIn(m, at, m.density[static_cast<size_t>(at)], c[0], c[1], c[2], u1);
}

/// What a ray that leaves the scene along a unit direction meets: the radiance as the
/// camera sees it, directly or in mirrors and through glass (`seen`: interpolated between
/// the pixels' centres, so that a map of a few hundred pixels across is no mosaic behind
/// the scene), or as it lights a surface (the pixel it falls in: the distribution's own
/// piecewise-constant function, so that light sampling draws exactly what it lights by,
/// and a small bright patch lights without noise); and the density with which
/// environmentSample picks the direction.
struct EnvironmentHit {
  glm::vec3 L;
  float pdf;
};
/// environmentHit at the map's (u, v) of a direction of height dz: the part after the
/// trigonometry, for a caller that has (u, v) already.
SPINDLE_LANE EnvironmentHit environmentHitAt(const EnvironmentMap& m, float u, float v, float dz, bool seen) {
  const int x = std::min(m.width - 1, std::max(0, static_cast<int>(u * static_cast<float>(m.width))));
  const int y = std::min(m.height - 1, std::max(0, static_cast<int>(v * static_cast<float>(m.height))));
  const size_t at = static_cast<size_t>(y) * static_cast<size_t>(m.width) + static_cast<size_t>(x);
  const float sinTheta = std::sqrt(std::max(0.0f, 1 - dz * dz));
  const float pdf = (m.sampled & (sinTheta > 0)) ? m.density[at] / (2 * kPiF * kPiF * sinTheta) : 0.0f;
  const float* c = &m.rgb[3 * at];
  return {seen ? environmentAt(m, u, v) : glm::vec3(c[0], c[1], c[2]), pdf};
}
SPINDLE_LANE EnvironmentHit environmentHit(const EnvironmentMap& m, float dx, float dy, float dz, bool seen) {
  float u, v;
  environmentUv(m, dx, dy, dz, u, v);
  return environmentHitAt(m, u, v, dz, seen);
}

}  // namespace spindle::SPINDLE_KERNEL_NS
