#include "trace/texture_image.h"

#include <algorithm>

#include "spindle/error.h"

namespace spindle {

size_t pyramidFloats(int width, int height, int channels) {
  size_t n = 0;
  for (int w = width, h = height;; w = std::max(1, (w + 1) / 2), h = std::max(1, (h + 1) / 2)) {
    n += static_cast<size_t>(w) * static_cast<size_t>(h) * static_cast<size_t>(channels);
    if (w == 1 && h == 1) return n;
  }
}

TextureImage makeTextureImage(int width, int height, int channels, std::vector<float> texels) {
  if (width <= 0 || height <= 0 || (channels != 1 && channels != 3) ||
      texels.size() != static_cast<size_t>(width) * static_cast<size_t>(height) * static_cast<size_t>(channels))
    throw RenderError("a texture of no pixels");
  TextureImage img;
  img.channels = channels;
  texels.reserve(pyramidFloats(width, height, channels));  // (a no-op when the caller reserved it: no copy at the peak)
  img.texels = std::move(texels);
  img.levels.push_back({width, height, 0});
  const size_t c = static_cast<size_t>(channels);
  // Each level halves the one above (rounding up: an odd row's last texel is averaged
  // with itself), a 2x2 box filter, down to 1x1.
  while (img.levels.back().width > 1 || img.levels.back().height > 1) {
    const TextureLevel from = img.levels.back();
    TextureLevel to{std::max(1, (from.width + 1) / 2), std::max(1, (from.height + 1) / 2), img.texels.size()};
    img.texels.resize(to.offset + static_cast<size_t>(to.width) * static_cast<size_t>(to.height) * c);
    const float* src = img.texels.data() + from.offset;
    float* dst = img.texels.data() + to.offset;
    for (int y = 0; y < to.height; ++y)
      for (int x = 0; x < to.width; ++x) {
        const int x0 = std::min(2 * x, from.width - 1), x1 = std::min(2 * x + 1, from.width - 1);
        const int y0 = std::min(2 * y, from.height - 1), y1 = std::min(2 * y + 1, from.height - 1);
        auto at = [&](int xi, int yi, size_t k) { return src[(static_cast<size_t>(yi) * static_cast<size_t>(from.width) + static_cast<size_t>(xi)) * c + k]; };
        for (size_t k = 0; k < c; ++k)
          dst[(static_cast<size_t>(y) * static_cast<size_t>(to.width) + static_cast<size_t>(x)) * c + k] =
              0.25f * ((at(x0, y0, k) + at(x1, y0, k)) + (at(x0, y1, k) + at(x1, y1, k)));
      }
    img.levels.push_back(to);
  }
  const float* last = img.texels.data() + img.levels.back().offset;
  img.mean = channels == 3 ? glm::vec3(last[0], last[1], last[2]) : glm::vec3(last[0]);
  return img;
}

}  // namespace spindle
