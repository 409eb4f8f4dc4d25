#include "trace/environment.h"

#include <algorithm>
#include <cmath>

#include "image/image_module.h"
#include "image/srgb_curve.h"
#include "trace/sampling.h"
#include "spindle/error.h"
#include "spindle/scene/scene_assets.h"
#include "spindle/support/constants.h"

namespace spindle {

EnvironmentMap makeEnvironmentMap(int width, int height, std::vector<float> rgb, float intensity, float rotationDegrees) {
  if (width <= 0 || height <= 0 || rgb.size() != 3 * static_cast<size_t>(width) * static_cast<size_t>(height))
    throw RenderError("environment map of no pixels");
  EnvironmentMap m;
  m.width = width, m.height = height;
  m.invWidth = 1.0 / width;
  m.rotation = static_cast<float>(rotationDegrees * kPi / 180);
  for (float& c : rgb) c = std::isfinite(c) && c > 0 ? c * intensity : 0.0f;
  m.rgb = std::move(rgb);
  // Each pixel's weight: its luminance (the mean of R, G, B, as the sky's) times the
  // sine of its row's centre latitude (the solid angle a row covers shrinks to the poles).
  const size_t w = static_cast<size_t>(width), h = static_cast<size_t>(height);
  std::vector<double> weight(w * h);
  double total = 0, luminanceBySolidAngle = 0;
  auto luminance = [&](size_t x, size_t y) {
    const float* c = &m.rgb[3 * (y * w + x)];
    return (static_cast<double>(c[0]) + c[1] + c[2]) / 3;
  };
  for (size_t y = 0; y < h; ++y) {
    const double sinTheta = std::sin(kPi * (static_cast<double>(y) + 0.5) / static_cast<double>(h));
    for (size_t x = 0; x < w; ++x) {
      const double lum = luminance(x, y);
      weight[y * w + x] = lum * sinTheta;
      total += weight[y * w + x];
      luminanceBySolidAngle += lum * sinTheta;
    }
  }
  // (Σ lum · sin θ · (2π/w) · (π/h) over 4π.)
  m.meanLuminance = static_cast<float>(luminanceBySolidAngle * (2 * kPi / static_cast<double>(w)) * (kPi / static_cast<double>(h)) / (4 * kPi));
  m.sampled = total > 0;
  m.density.assign(w * h, 0.0f);
  if (!m.sampled) return m;
  buildAliasTable(weight, total, m.keep, m.alias);
  // The density over the unit square: a pixel's chance, times w·h.
  for (size_t k = 0; k < w * h; ++k) m.density[k] = static_cast<float>(weight[k] / total * static_cast<double>(w * h));
  return m;
}

EnvironmentMap readEnvironmentMap(const SceneDesc& scene, int frame) {
  const EnvironmentDesc& e = scene.environment;
  const std::string path = assetFileAt(scene, e.path, e.animated, e.frameOffset, frame, e.loc);
  ImageData img;
  const modules::ModuleStatus status = image_module::get().readImage(path, img);
  if (status.kind != modules::ModuleStatus::Ok) throw SceneError(e.loc, "environment: " + status.message);
  const size_t nc = img.channels.size();
  if (nc == 2 || nc == 0 || img.width <= 0 || img.height <= 0)
    throw SceneError(e.loc, "environment: '" + path + "' has " + std::to_string(nc) + " channels; a map needs 1 (grey), 3 or 4");
  int ch[3] = {0, nc >= 3 ? 1 : 0, nc >= 3 ? 2 : 0};
  if (img.channel("R") >= 0 && img.channel("G") >= 0 && img.channel("B") >= 0) ch[0] = img.channel("R"), ch[1] = img.channel("G"), ch[2] = img.channel("B");
  // An 8- or 16-bit map (a PNG, a JPEG) is sRGB unless the scene says otherwise.
  const bool srgb = e.colorspace == TextureColorspace::Srgb || (e.colorspace == TextureColorspace::Auto && !img.floating);
  const size_t w = static_cast<size_t>(img.width);
  std::vector<float> rgb(3 * w * static_cast<size_t>(img.height));
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      for (int c = 0; c < 3; ++c) {
        const float v = img.at(x, y, ch[c]);
        rgb[3 * (static_cast<size_t>(y) * w + static_cast<size_t>(x)) + static_cast<size_t>(c)] = srgb ? srgb::decode(std::min(std::max(v, 0.0f), 1.0f)) : v;
      }
  return makeEnvironmentMap(img.width, img.height, std::move(rgb), static_cast<float>(e.intensity), static_cast<float>(e.rotation));
}

}  // namespace spindle
