#include "trace/environment.h"

#include <cmath>

#include "spindle/error.h"
#include "spindle/support/constants.h"

namespace spindle {

EnvironmentMap makeEnvironmentMap(int width, int height, std::vector<float> rgb, float intensity, float rotationDegrees) {
  if (width <= 0 || height <= 0 || rgb.size() != 3 * static_cast<size_t>(width) * static_cast<size_t>(height))
    throw RenderError("environment map of no pixels");
  EnvironmentMap m;
  m.width = width, m.height = height;
  m.rotation = static_cast<float>(rotationDegrees * kPi / 180);
  for (float& c : rgb) c = std::isfinite(c) && c > 0 ? c * intensity : 0.0f;
  m.rgb = std::move(rgb);
  // Each pixel's weight: its luminance (the mean of R, G, B, as the sky's) times the
  // sine of its row's centre latitude (the solid angle a row covers shrinks to the poles).
  const size_t w = static_cast<size_t>(width), h = static_cast<size_t>(height);
  std::vector<double> weight(w * h), rowSum(h, 0.0);
  double total = 0, luminanceBySolidAngle = 0;
  for (size_t y = 0; y < h; ++y) {
    const double sinTheta = std::sin(kPi * (static_cast<double>(y) + 0.5) / static_cast<double>(h));
    for (size_t x = 0; x < w; ++x) {
      const float* c = &m.rgb[3 * (y * w + x)];
      const double lum = (static_cast<double>(c[0]) + c[1] + c[2]) / 3;
      weight[y * w + x] = lum * sinTheta;
      rowSum[y] += weight[y * w + x];
      luminanceBySolidAngle += lum * sinTheta;
    }
    total += rowSum[y];
  }
  // (Σ lum · sin θ · (2π/w) · (π/h) over 4π.)
  m.meanLuminance = static_cast<float>(luminanceBySolidAngle * (2 * kPi / static_cast<double>(w)) * (kPi / static_cast<double>(h)) / (4 * kPi));
  m.sampled = total > 0;
  m.rowCdf.assign(h + 1, 0.0f);
  m.colCdf.assign(h * (w + 1), 0.0f);
  m.density.assign(w * h, 0.0f);
  if (!m.sampled) return m;
  double acc = 0;
  for (size_t y = 0; y < h; ++y) {
    acc += rowSum[y];
    m.rowCdf[y + 1] = static_cast<float>(acc / total);
    float* col = &m.colCdf[y * (w + 1)];
    double inRow = 0;
    for (size_t x = 0; x < w; ++x) {
      inRow += weight[y * w + x];
      col[x + 1] = rowSum[y] > 0 ? static_cast<float>(inRow / rowSum[y]) : static_cast<float>(x + 1) / static_cast<float>(w);
    }
    col[w] = 1;
  }
  m.rowCdf[h] = 1;
  // The density over the unit square: a pixel's chance is the float CDFs' steps (what
  // sampling does), times w·h.
  for (size_t y = 0; y < h; ++y) {
    const float pRow = m.rowCdf[y + 1] - m.rowCdf[y];
    const float* col = &m.colCdf[y * (w + 1)];
    for (size_t x = 0; x < w; ++x)
      m.density[y * w + x] = pRow * (col[x + 1] - col[x]) * static_cast<float>(w) * static_cast<float>(h);
  }
  return m;
}

}  // namespace spindle
